// Routing: a pure function from a request (and what it may read) to a response.
// No sockets here, so every route is unit-tested directly.
#pragma once

#include "api/backend.h"
#include "api/http_types.h"
#include "api/static_files.h"

namespace physiod::api {

struct RouteContext {
  const Backend& backend;
  const StaticFiles& files;
};

Response route(const Request& req, const RouteContext& ctx);

}  // namespace physiod::api
