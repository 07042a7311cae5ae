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

// nullopt when the target is not origin-form ("/..."), holds a byte that is not printable
// ASCII (RFC 3986 section 2: other bytes travel percent-encoded), or its encoding is
// broken (a '%' not followed by two hex digits, an encoded NUL, or a decoded path that is
// not UTF-8, RFC 3987 section 3.1).
inline constexpr std::string_view kTargetRule =
    "a request target is '/' then printable ASCII, other bytes percent-encoded as UTF-8 (RFC 3986 section 2.1)";
std::optional<Target> parse_target(std::string_view raw);

std::optional<std::string> percent_decode(std::string_view s);

// `s` percent-encoded for a query value or a path segment: every byte but the unreserved
// ones (ALPHA, DIGIT, "-", ".", "_", "~"; RFC 3986 section 2.3) as %XX (upper-case hex).
// percent_decode() gives `s` back.
std::string percent_encode(std::string_view s);

// The raw (still percent-encoded) value of the first parameter `name` of a raw query
// ("a=1&b=2": RFC 3986 section 3.4 with the name=value pairs of URL forms); nullopt
// without one. A parameter without '=' has no value and is not counted.
std::optional<std::string_view> raw_query_parameter(std::string_view query, std::string_view name);

}  // namespace physiod::api
