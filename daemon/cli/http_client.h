// A small synchronous HTTP client for physio's daemon commands (Boost.Beast).
#pragma once

#include <string>

namespace physiod::cli {

struct Url {
  std::string host;
  std::string port;
  std::string path;  // target, starts with '/'
};

// Accepts http://host[:port][/path]; throws std::invalid_argument otherwise.
Url parse_url(const std::string& url);

struct HttpReply {
  unsigned status = 0;
  std::string content_type;
  std::string body;
};

// What a request carries besides its target and body.
struct RequestOptions {
  std::string token;  // the API token, sent as "Authorization: Bearer TOKEN" (RFC 6750 section 2.1); empty: none
  int timeout_s = 5;
};

// Throws std::runtime_error with a clear message (connection refused, timeout, ...).
HttpReply http_get(const Url& url, const RequestOptions& options = {});
// POST with a JSON body (may be empty); errors as http_get.
HttpReply http_post(const Url& url, const std::string& json_body, const RequestOptions& options = {});

}  // namespace physiod::cli
