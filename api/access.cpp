// The access rules (see access.h).
#include "api/access.h"

#include <optional>

#include "api/bearer.h"
#include "api/constant_time.h"
#include "api/paths.h"

namespace physiod::api {
namespace {

namespace http = boost::beast::http;

bool is_read(http::verb m) { return m == http::verb::get || m == http::verb::head; }

}  // namespace

AccessNeed access_need(std::string_view path) {
  if (!path.starts_with(kApiPrefix) || path == kOpenApiPath) return AccessNeed::open;
  if (path == kHealthPath || path == kWatchPath) return AccessNeed::live_read;
  return AccessNeed::token;
}

AccessDecision authorize(const AccessRequest& request, const AccessPolicy& policy) {
  const AccessNeed need = access_need(request.path);
  if (need == AccessNeed::open) return {};
  if (need == AccessNeed::live_read && (request.peer_loopback || policy.open_read)) return {};
  std::optional<std::string> presented;
  if (!request.authorization.empty()) {
    presented = bearer_token(request.authorization);
    if (!presented)
      return {AccessVerdict::no_token, "the Authorization header is not 'Bearer TOKEN' (RFC 6750 section 2.1)"};
  } else if (is_read(request.method)) {
    presented = query_token(request.query);
  } else if (query_token(request.query)) {
    return {AccessVerdict::no_token, "a write takes the token in 'Authorization: Bearer TOKEN', not in its URL"};
  }
  if (!presented)
    return {AccessVerdict::no_token, "this route needs the API token: 'Authorization: Bearer TOKEN'" +
                                         std::string(is_read(request.method) ? " or ?token=TOKEN" : "") +
                                         " ('physio token' prints it)"};
  if (!constant_time_equal(*presented, policy.token)) return {AccessVerdict::wrong_token, "wrong API token"};
  return {};
}

}  // namespace physiod::api
