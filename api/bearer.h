// Where a client puts the API token: the Authorization header's Bearer credentials
// (RFC 6750 section 2.1), or a `token` query parameter where a browser cannot set a header
// (a WebSocket handshake, a download link; the form of RFC 6750 section 2.3, with the
// parameter named `token`). Also the syntax a token must have.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace physiod::api {

// The token of "Bearer TOKEN" (the scheme case-insensitive, RFC 9110 section 11.1; one or
// more spaces after it); nullopt for another scheme or no token.
std::optional<std::string> bearer_token(std::string_view authorization);

// The percent-decoded value of the first `token` parameter of a raw query ("a=1&token=T");
// nullopt without one, or when its encoding is broken.
std::optional<std::string> query_token(std::string_view query);

// A token is at least this long: 16 random characters of the 66 allowed hold 96 bits;
// fewer are guessable however they are chosen.
inline constexpr std::size_t kMinTokenChars = 16;
// The longest token accepted (a header line's worth; ours are 64).
inline constexpr std::size_t kMaxTokenChars = 256;

// Empty when `token` may be a token: kMinTokenChars to kMaxTokenChars characters, each
// unreserved in a URL (ALPHA, DIGIT, "-", ".", "_", "~": RFC 3986 section 2.3), so that
// it travels in a query and a QR code as it is, and is a valid b64token (RFC 6750 section
// 2.1). Otherwise the reason, for the configuration's error message.
std::string token_syntax_error(std::string_view token);

}  // namespace physiod::api
