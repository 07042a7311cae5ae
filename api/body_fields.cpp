// The shared checks of request bodies (see body_fields.h).
#include "api/body_fields.h"

#include <cmath>

#include "model/text/number_format.h"
#include "model/text/utf8.h"

namespace physiod::api {

std::variant<nlohmann::json, BodyError> parse_body_object(std::string_view body) {
  nlohmann::json j = nlohmann::json::parse(body, nullptr, false);
  if (j.is_discarded()) return BodyError{http::status::unsupported_media_type, "the body is not JSON"};
  if (!j.is_object()) return shape_error("the body must be a JSON object");
  return j;
}

BodyError shape_error(std::string message) { return {http::status::bad_request, std::move(message)}; }
BodyError impossible_error(std::string message) { return {http::status::unprocessable_entity, std::move(message)}; }

std::optional<BodyError> refuse_unknown_members(const nlohmann::json& object, std::initializer_list<std::string_view> known,
                                                std::string_view prefix) {
  for (const auto& [key, value] : object.items()) {
    bool found = false;
    for (std::string_view k : known) found = found || key == k;
    if (found) continue;
    std::string list;
    for (std::string_view k : known) list += (list.empty() ? "" : ", ") + std::string(k);
    // The key is UTF-8 (the JSON parser refuses any other); the JSON writer escapes it.
    return shape_error("unknown field " + std::string(prefix) + key + " (known: " + list + ")");
  }
  return std::nullopt;
}

std::optional<BodyError> read_number(const nlohmann::json& object, const NumberRange& r, std::string_view prefix,
                                     std::optional<double>& out) {
  const auto it = object.find(r.member);
  if (it == object.end() || it->is_null()) return std::nullopt;
  const std::string name = std::string(prefix) + r.member;
  if (!it->is_number()) return shape_error(name + " must be a number");
  const double v = it->get<double>();
  if (!std::isfinite(v) || v < r.lo || v > r.hi)
    return impossible_error(name + " must lie in [" + text::shortest(r.lo) + ", " + text::shortest(r.hi) + "] (got " +
                            text::shortest(v) + ")");
  out = v;
  return std::nullopt;
}

std::optional<BodyError> read_whole(const nlohmann::json& object, const NumberRange& r, std::string_view prefix,
                                    std::optional<int>& out) {
  std::optional<double> v;
  if (std::optional<BodyError> e = read_number(object, r, prefix, v)) return e;
  if (!v) return std::nullopt;
  if (*v != std::floor(*v)) return shape_error(std::string(prefix) + r.member + " must be a whole number");
  out = static_cast<int>(*v);
  return std::nullopt;
}

std::optional<BodyError> read_text(const nlohmann::json& object, const char* member, std::string_view prefix,
                                   std::size_t min_bytes, std::size_t max_bytes, bool required, std::string& out) {
  const std::string name = std::string(prefix) + member;
  const auto it = object.find(member);
  if (it == object.end() || it->is_null()) {
    if (required) return shape_error(name + " is required (a string)");
    return std::nullopt;
  }
  if (!it->is_string()) return shape_error(name + " must be a string");
  const std::string& v = it->get_ref<const std::string&>();
  if (v.size() < min_bytes || v.size() > max_bytes || !text::is_valid_utf8(v))
    return impossible_error(name + " must be " + std::to_string(min_bytes) + " to " + std::to_string(max_bytes) +
                            " bytes of UTF-8 (got " + std::to_string(v.size()) + " bytes)");
  out = v;
  return std::nullopt;
}

}  // namespace physiod::api
