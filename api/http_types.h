// The request and response types the server and router share.
#pragma once

#include <boost/beast/http.hpp>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace physiod::api {

namespace http = boost::beast::http;
using Request = http::request<http::string_body>;
using Response = http::response<http::string_body>;

// A JSON response; body is `json_text(body)` (json_text.h): valid UTF-8 whatever its strings hold.
Response json_response(http::status status, const nlohmann::json& body, unsigned version = 11,
                       bool keep_alive = true);

// Why a request's body was refused, with the status that says so: 415 for a body that is
// not JSON, 400 for JSON that is not the route's shape (a member missing or of the wrong
// kind, named), 422 for the right shape saying something impossible (a value out of its
// range, named).
struct BodyError {
  http::status status = http::status::bad_request;
  std::string message;
};

// Whether a Content-Type names JSON (application/json or a +json type, parameters
// ignored). An absent header is judged by the body itself.
bool is_json_content_type(std::string_view content_type);

// {"error": {"status": 404, "reason": "Not Found", "message": ...}}
Response error_response(http::status status, std::string_view message, unsigned version = 11,
                        bool keep_alive = true);

}  // namespace physiod::api
