// The API's fixed paths that more than one part of api/ matches on (the router, the
// access rules).
#pragma once

#include <string_view>

namespace physiod::api {

inline constexpr std::string_view kApiPrefix = "/api/";
inline constexpr std::string_view kHealthPath = "/api/v1/health";
// The WebSocket watch's target; a plain GET of it gets 426 Upgrade Required.
inline constexpr std::string_view kWatchPath = "/api/v1/watch";
// The OpenAPI document of every route (api/openapi.json), open to every caller.
inline constexpr std::string_view kOpenApiPath = "/api/v1/openapi.json";

}  // namespace physiod::api
