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
  Backend& backend;  // called from one thread only (ServerOptions::backend, else the server's)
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
// A GET or HEAD of a session's output model asking for a re-fit (?kernel, ?order): the
// HTTP session runs it on the re-fit executor (server_options.h), not the backend's.
bool is_refit_request(const Request& req);

// The 401 for a request the caller may not make (access.h), with
// "WWW-Authenticate: Bearer" (RFC 6750 section 3); nullopt when it may. route() applies
// it first; the HTTP session applies it to a watch upgrade before the handshake. A 401
// comes from here only, which the session's refusal log relies on.
std::optional<Response> access_refusal(const Request& req, const RouteContext& ctx, const Caller& caller);

Response route(const Request& req, const RouteContext& ctx, const Caller& caller);

// A download the server writes piece by piece (GET /api/v1/sessions/{id}/imu): its head
// (status 200, chunked, its headers) and its source.
using StreamHead = http::response<http::empty_body>;
struct StreamedAnswer {
  StreamHead head;
  std::function<std::optional<std::string>()> next;
};
// The streamed answer to `req` when it is a GET of a streamed route that the access rules
// allow and the backend serves; nullopt otherwise, and route() answers it (its refusal,
// its error, a HEAD). route() answers an allowed GET of it too, with the pieces drained
// into one body: the pure form the router's tests read; the HTTP session streams instead.
std::optional<StreamedAnswer> streamed_route(const Request& req, const RouteContext& ctx, const Caller& caller);

}  // namespace physiod::api
