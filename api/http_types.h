// The request and response types the server and router share.
#pragma once

#include <boost/beast/http.hpp>
#include <nlohmann/json.hpp>
#include <string_view>

namespace physiod::api {

namespace http = boost::beast::http;
using Request = http::request<http::string_body>;
using Response = http::response<http::string_body>;

// A JSON response; body is `json_text(body)` (json_text.h): valid UTF-8 whatever its strings hold.
Response json_response(http::status status, const nlohmann::json& body, unsigned version = 11,
                       bool keep_alive = true);

// {"error": {"status": 404, "reason": "Not Found", "message": ...}}
Response error_response(http::status status, std::string_view message, unsigned version = 11,
                        bool keep_alive = true);

}  // namespace physiod::api
