// The REST API's route table: every path under /api/ that physiod serves, the methods each
// takes and the statuses each can answer. Data, not code: the router (router.cpp)
// dispatches on the matched route and answers 405 with the route's Allow list from it,
// and tests/api/openapi_test.cpp holds it against the hand-written OpenAPI document
// (api/openapi.json, served at GET /api/v1/openapi.json) and against the router's own
// answers, so that the three cannot drift apart.
//
// A path template's segment "{id}" matches a positive decimal integer of 1 to 18 digits
// (below 2^63, the range of SQLite's rowid), which the match returns.
// Statuses: those the route's handler or the access rules (401, access.h) can answer for
// a well-formed target, and 503 on every route that reads or writes the store (all but
// health, the watch and the document: Unavailable, backend.h); 101 is the watch's upgrade, which the HTTP session answers
// (http_session.h, is_watch_upgrade() of router.h: a GET asking for a WebSocket). Every route also answers 400 to
// a malformed target (target.h) before it is matched, and 405 to a method it lacks, and
// the server's parser (http_session.h) answers 400, 413 and 431 before any route; the
// document states these once, in its description, as this comment does here.
#pragma once

#include <boost/beast/http/status.hpp>
#include <boost/beast/http/verb.hpp>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace physiod::api {

enum class RouteId {
  health,
  watch,
  openapi,
  sessions,
  session,
  session_stop,
  session_markers,
  session_breaths_csv,
  session_grid_csv,
  session_events,
  session_imu,
  session_models,
  session_model_vo2,
  session_model_vco2,
  athletes,
  athlete,
  athlete_export,
  calibrations,
  calibration_procedure,
  calibration_skip,
  calibration_retry,
  calibration_cancel,
  calibration_finish,
  calibration_import,
  calibration,
  calibration_activate,
  simulation_imu,
};

struct Operation {
  boost::beast::http::verb method;
  std::vector<boost::beast::http::status> statuses;
};

struct RouteSpec {
  RouteId id;
  std::string_view path;  // the template, as in the OpenAPI document's "paths"
  std::vector<Operation> operations;
};

std::span<const RouteSpec> route_table();

struct RouteMatch {
  const RouteSpec* spec = nullptr;  // never null in a match
  std::optional<std::int64_t> id;   // the {id} segment, when the template has one
};

// The route a decoded path names; nullopt when none does.
std::optional<RouteMatch> match_route(std::string_view path);

// Whether the route takes the method, and its methods as an Allow header lists them
// (RFC 9110 section 10.2.1), in the table's order.
const Operation* find_operation(const RouteSpec& spec, boost::beast::http::verb method);
std::string allow_list(const RouteSpec& spec);

}  // namespace physiod::api
