// Routing: a pure function from a request (and what it may read) to a response.
// No sockets here, so every route is unit-tested directly.
#pragma once

#include "api/backend.h"
#include "api/http_types.h"
#include "api/static_files.h"

namespace physiod::api {

class WatchHub;

struct RouteContext {
  Backend& backend;  // called from the server's thread only
  const StaticFiles& files;
  WatchHub* watch = nullptr;  // the WebSocket watch (watch_hub.h); none: the watch answers 503
};

// The WebSocket watch's target; a plain GET of it gets 426 Upgrade Required.
inline constexpr std::string_view kWatchPath = "/api/v1/watch";

// True when `req` asks to upgrade the connection to the watch (the HTTP session then
// hands it to a WatchSession instead of calling route()).
bool is_watch_upgrade(const Request& req);

Response route(const Request& req, const RouteContext& ctx);

}  // namespace physiod::api
