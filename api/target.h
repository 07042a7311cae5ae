// Splitting and percent-decoding of an HTTP request target (RFC 3986 section 2.1).
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace physiod::api {

struct Target {
  std::string path;   // decoded, starts with '/'
  std::string query;  // raw, without '?'
};

// nullopt when the target is not origin-form ("/..."), or its encoding is broken
// (a '%' not followed by two hex digits, or an encoded NUL).
std::optional<Target> parse_target(std::string_view raw);

std::optional<std::string> percent_decode(std::string_view s);

}  // namespace physiod::api
