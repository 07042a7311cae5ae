// The one place where physiod turns JSON into text (HTTP bodies, watch frames, the
// physio command's outputs). Strings in a JSON value may hold outside bytes (a request
// target, a header, a column name, a device's line) that are not UTF-8; nlohmann's
// default dump() throws type_error.316 on them. Here each invalid byte becomes U+FFFD,
// so that every text physiod writes is valid JSON (RFC 8259 section 8.1) by construction.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <variant>

namespace physiod::api {

// `indent` < 0: one line; otherwise pretty-printed with that many spaces.
template <class Json>
std::string json_text(const Json& j, int indent = -1) {
  return j.dump(indent, ' ', false, Json::error_handler_t::replace);
}

// A JSON text, or why it is not one, as one line for a person ("line L, column C: what",
// without the library's "[json.exception.parse_error.101] parse error at" prefix; the
// bytes it quotes from the input are escaped by whoever prints the line,
// model/text/utf8.h). nlohmann's throwing parse (the one that says where the error is)
// raises parse_error for bad syntax and out_of_range.406 for a number beyond a double
// ("4E4444"); both are a bad text here, never an exception out of a request handler.
inline std::variant<nlohmann::json, std::string> parse_json(std::string_view text) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    std::string_view m = e.what();
    if (const auto at = m.find("] "); at != std::string_view::npos) m.remove_prefix(at + 2);
    if (m.starts_with("parse error at ")) m.remove_prefix(sizeof "parse error at " - 1);
    return std::string(m);
  }
}

}  // namespace physiod::api
