// A small synchronous HTTP client for physio's daemon commands (Boost.Beast).
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <string_view>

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
// GET of a download of any size: a 200's body goes to `sink` piece by piece as it arrives
// (at most kDownloadPieceBytes each; the reply's body stays empty); another status's body
// (the API's error JSON) is the reply's body, and `sink` is not called. A sink that returns
// false (its output failed) ends the download with std::runtime_error; errors as http_get.
inline constexpr std::size_t kDownloadPieceBytes = 64 << 10;
HttpReply http_download(const Url& url, const RequestOptions& options,
                        const std::function<bool(std::string_view)>& sink);
// POST with a JSON body (may be empty); errors as http_get.
HttpReply http_post(const Url& url, const std::string& json_body, const RequestOptions& options = {});

}  // namespace physiod::cli
