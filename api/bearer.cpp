// Parsing of presented tokens (see bearer.h).
#include "api/bearer.h"

#include <algorithm>
#include <cctype>

#include "api/target.h"

namespace physiod::api {
namespace {

constexpr std::string_view kScheme = "bearer";
constexpr std::string_view kParameter = "token";

bool is_unreserved(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '.' || c == '_' || c == '~';
}

}  // namespace

std::optional<std::string> bearer_token(std::string_view authorization) {
  if (authorization.size() <= kScheme.size()) return std::nullopt;
  for (std::size_t i = 0; i < kScheme.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(authorization[i])) != kScheme[i]) return std::nullopt;
  std::string_view rest = authorization.substr(kScheme.size());
  if (rest.front() != ' ') return std::nullopt;  // "Bearerx ..." is another scheme
  rest.remove_prefix(std::min(rest.find_first_not_of(' '), rest.size()));
  while (!rest.empty() && (rest.back() == ' ' || rest.back() == '\t')) rest.remove_suffix(1);
  if (rest.empty()) return std::nullopt;
  return std::string(rest);
}

std::optional<std::string> query_token(std::string_view query) {
  const std::optional<std::string_view> raw = raw_query_parameter(query, kParameter);
  if (!raw) return std::nullopt;
  return percent_decode(*raw);
}

std::string token_syntax_error(std::string_view token) {
  if (token.size() < kMinTokenChars || token.size() > kMaxTokenChars)
    return "a token has " + std::to_string(kMinTokenChars) + " to " + std::to_string(kMaxTokenChars) +
           " characters (this one " + std::to_string(token.size()) + ")";
  if (!std::all_of(token.begin(), token.end(), is_unreserved))
    return "a token holds only letters, digits and - . _ ~ (RFC 3986 section 2.3)";
  return {};
}

}  // namespace physiod::api
