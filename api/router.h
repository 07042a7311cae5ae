// Routing: a pure function from a request (and what it may read) to a response.
// No sockets here, so every route is unit-tested directly.
#pragma once

#include <optional>

#include "api/access.h"
#include "api/backend.h"
#include "api/http_types.h"
#include "api/paths.h"
#include "api/static_files.h"

namespace physiod::api {

class WatchHub;

struct RouteContext {
  Backend& backend;  // called from the server's thread only
  const StaticFiles& files;
  WatchHub* watch = nullptr;  // the WebSocket watch (watch_hub.h); none: the watch answers 503
  // Who may do what (access.h); none: every route that needs the token is refused.
  const AccessPolicy* access = nullptr;
};

// The connection a request came on, as far as routing cares.
struct Caller {
  bool loopback = false;  // peer.h
};

// True when `req` asks to upgrade the connection to the watch (the HTTP session then
// hands it to a WatchSession instead of calling route()).
bool is_watch_upgrade(const Request& req);

// The 401 for a request the caller may not make (access.h), with
// "WWW-Authenticate: Bearer" (RFC 6750 section 3); nullopt when it may. route() applies
// it first; the HTTP session applies it to a watch upgrade before the handshake. A 401
// comes from here only, which the session's refusal log relies on.
std::optional<Response> access_refusal(const Request& req, const RouteContext& ctx, const Caller& caller);

Response route(const Request& req, const RouteContext& ctx, const Caller& caller);

}  // namespace physiod::api
