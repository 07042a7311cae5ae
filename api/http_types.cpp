// JSON and error responses.
#include "api/http_types.h"

#include "api/json_text.h"

namespace physiod::api {

bool is_json_content_type(std::string_view content_type) {
  if (content_type.empty()) return true;
  std::string type(content_type.substr(0, content_type.find(';')));
  while (!type.empty() && (type.back() == ' ' || type.back() == '\t')) type.pop_back();
  for (char& c : type) c = static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);  // RFC 9110 8.3.1: case-insensitive
  return type == "application/json" || (type.starts_with("application/") && type.ends_with("+json"));
}

Response json_response(http::status status, const nlohmann::json& body, unsigned version, bool keep_alive) {
  Response res{status, version};
  res.set(http::field::content_type, "application/json");
  res.set(http::field::cache_control, "no-store");
  res.keep_alive(keep_alive);
  res.body() = json_text(body);
  res.prepare_payload();
  return res;
}

Response error_response(http::status status, std::string_view message, unsigned version, bool keep_alive) {
  const nlohmann::json body = {{"error",
                                {{"status", static_cast<unsigned>(status)},
                                 {"reason", std::string(http::obsolete_reason(status))},
                                 {"message", std::string(message)}}}};
  return json_response(status, body, version, keep_alive);
}

}  // namespace physiod::api
