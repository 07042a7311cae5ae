// The REST API's route table and its path matcher (routes.h).
#include "api/routes.h"

#include <charconv>

#include "api/paths.h"
#include "api/session_json.h"

namespace physiod::api {
namespace {

using http_status = boost::beast::http::status;
using verb = boost::beast::http::verb;

std::vector<Operation> read_only(const std::vector<http_status>& statuses) {
  return {{verb::get, statuses}, {verb::head, statuses}};
}

std::vector<RouteSpec> with_store_statuses(std::vector<RouteSpec> routes) {
  for (RouteSpec& r : routes) {
    if (r.id == RouteId::health || r.id == RouteId::watch || r.id == RouteId::openapi ||
        r.id == RouteId::simulation_imu)
      continue;
    for (Operation& op : r.operations) op.statuses.push_back(http_status::service_unavailable);
  }
  return routes;
}

const std::vector<RouteSpec>& table() {
  // A download: the file, or no such session / athlete.
  static const std::vector<http_status> kExportStatuses = {http_status::ok, http_status::unauthorized,
                                                           http_status::not_found};
  // An output's model, or its re-fit: a bad kernel or order (400), a running session
  // (409: its grid is stored at its end), a fit that failed (422), one already running (429).
  static const std::vector<http_status> kModelStatuses = {
      http_status::ok,       http_status::bad_request,          http_status::unauthorized,     http_status::not_found,
      http_status::conflict, http_status::unprocessable_entity, http_status::too_many_requests};
  // skip, cancel, finish: the procedure's new state, or none is running.
  static const std::vector<Operation> kProcedureCommand = {
      {verb::post, {http_status::ok, http_status::unauthorized, http_status::conflict}}};
  static const std::vector<RouteSpec> kTable = with_store_statuses({
      {RouteId::health,
       kHealthPath,
       {{verb::get, {http_status::ok, http_status::unauthorized}}, {verb::head, {http_status::ok, http_status::unauthorized}}}},
      {RouteId::watch,
       kWatchPath,
       {{verb::get,
         {http_status::switching_protocols, http_status::unauthorized, http_status::upgrade_required,
          http_status::service_unavailable}}}},
      {RouteId::openapi, kOpenApiPath, {{verb::get, {http_status::ok}}, {verb::head, {http_status::ok}}}},
      {RouteId::sessions,
       kSessionsPath,
       {{verb::get, {http_status::ok, http_status::bad_request, http_status::unauthorized}},
        {verb::head, {http_status::ok, http_status::bad_request, http_status::unauthorized}},
        {verb::post,
         {http_status::created, http_status::bad_request, http_status::unauthorized, http_status::conflict,
          http_status::unsupported_media_type, http_status::unprocessable_entity}}}},
      {RouteId::session,
       "/api/v1/sessions/{id}",
       {{verb::get, {http_status::ok, http_status::unauthorized, http_status::not_found}},
        {verb::head, {http_status::ok, http_status::unauthorized, http_status::not_found}},
        {verb::delete_, {http_status::no_content, http_status::unauthorized, http_status::not_found, http_status::conflict}}}},
      {RouteId::session_stop,
       "/api/v1/sessions/{id}/stop",
       {{verb::post, {http_status::ok, http_status::unauthorized, http_status::not_found, http_status::conflict}}}},
      {RouteId::session_markers,
       "/api/v1/sessions/{id}/markers",
       {{verb::post,
         {http_status::created, http_status::bad_request, http_status::unauthorized, http_status::not_found,
          http_status::conflict, http_status::unsupported_media_type, http_status::unprocessable_entity}}}},
      {RouteId::session_breaths_csv, "/api/v1/sessions/{id}/breaths.csv", read_only(kExportStatuses)},
      {RouteId::session_grid_csv,
       "/api/v1/sessions/{id}/session.csv",
       read_only({http_status::ok, http_status::unauthorized, http_status::not_found, http_status::conflict})},
      {RouteId::session_events, "/api/v1/sessions/{id}/events", read_only(kExportStatuses)},
      {RouteId::session_imu,
       "/api/v1/sessions/{id}/imu",
       read_only({http_status::ok, http_status::bad_request, http_status::unauthorized, http_status::not_found})},
      {RouteId::session_models, "/api/v1/sessions/{id}/models", read_only(kExportStatuses)},
      // One path per output (the matcher's variable segment is the id alone).
      {RouteId::session_model_vo2, "/api/v1/sessions/{id}/models/vo2", read_only(kModelStatuses)},
      {RouteId::session_model_vco2, "/api/v1/sessions/{id}/models/vco2", read_only(kModelStatuses)},
      {RouteId::athletes,
       "/api/v1/athletes",
       {{verb::get, {http_status::ok, http_status::unauthorized}},
        {verb::head, {http_status::ok, http_status::unauthorized}},
        {verb::post,
         {http_status::created, http_status::bad_request, http_status::unauthorized,
          http_status::unsupported_media_type, http_status::unprocessable_entity}}}},
      {RouteId::athlete,
       "/api/v1/athletes/{id}",
       {{verb::get, {http_status::ok, http_status::unauthorized, http_status::not_found}},
        {verb::head, {http_status::ok, http_status::unauthorized, http_status::not_found}},
        {verb::put,
         {http_status::ok, http_status::bad_request, http_status::unauthorized, http_status::not_found,
          http_status::unsupported_media_type, http_status::unprocessable_entity}},
        {verb::delete_,
         {http_status::no_content, http_status::bad_request, http_status::unauthorized, http_status::not_found,
          http_status::conflict}}}},
      {RouteId::athlete_export, "/api/v1/athletes/{id}/export", read_only(kExportStatuses)},
      {RouteId::calibrations,
       "/api/v1/calibrations",
       {{verb::get, {http_status::ok, http_status::unauthorized}},
        {verb::head, {http_status::ok, http_status::unauthorized}},
        {verb::post,
         {http_status::created, http_status::bad_request, http_status::unauthorized, http_status::conflict,
          http_status::unsupported_media_type, http_status::unprocessable_entity}}}},
      {RouteId::calibration_procedure,
       "/api/v1/calibrations/procedure",
       read_only({http_status::ok, http_status::unauthorized, http_status::not_found})},
      {RouteId::calibration_skip, "/api/v1/calibrations/procedure/skip", kProcedureCommand},
      {RouteId::calibration_retry,
       "/api/v1/calibrations/procedure/retry",
       {{verb::post,
         {http_status::ok, http_status::bad_request, http_status::unauthorized, http_status::conflict,
          http_status::unsupported_media_type, http_status::unprocessable_entity}}}},
      {RouteId::calibration_cancel, "/api/v1/calibrations/procedure/cancel", kProcedureCommand},
      {RouteId::calibration_finish, "/api/v1/calibrations/procedure/finish", kProcedureCommand},
      {RouteId::calibration_import,
       "/api/v1/calibrations/import",
       {{verb::post,
         {http_status::created, http_status::bad_request, http_status::unauthorized,
          http_status::unsupported_media_type, http_status::unprocessable_entity}}}},
      {RouteId::calibration,
       "/api/v1/calibrations/{id}",
       read_only({http_status::ok, http_status::unauthorized, http_status::not_found})},
      {RouteId::calibration_activate,
       "/api/v1/calibrations/{id}/activate",
       {{verb::post,
         {http_status::ok, http_status::unauthorized, http_status::not_found, http_status::conflict,
          http_status::unprocessable_entity}}}},
      {RouteId::simulation_imu,
       "/api/v1/simulation/imu",
       {{verb::put,
         {http_status::ok, http_status::bad_request, http_status::unauthorized, http_status::not_found,
          http_status::unsupported_media_type, http_status::unprocessable_entity}},
        {verb::delete_, {http_status::ok, http_status::unauthorized, http_status::not_found}}}},
  });
  return kTable;
}

constexpr std::string_view kIdSegment = "{id}";
constexpr std::size_t kMaxIdDigits = 18;  // below 2^63

std::optional<std::int64_t> parse_id(std::string_view s) {
  if (s.empty() || s.size() > kMaxIdDigits) return std::nullopt;
  for (char c : s)
    if (c < '0' || c > '9') return std::nullopt;
  std::int64_t id = 0;
  std::from_chars(s.data(), s.data() + s.size(), id);
  if (id <= 0) return std::nullopt;
  return id;
}

// The '/'-separated segments after the leading '/' (empty ones kept: "/a//b/" has four).
std::vector<std::string_view> segments(std::string_view path) {
  std::vector<std::string_view> out;
  if (!path.starts_with('/')) return out;
  path.remove_prefix(1);
  for (std::size_t slash; (slash = path.find('/')) != std::string_view::npos; path.remove_prefix(slash + 1))
    out.push_back(path.substr(0, slash));
  out.push_back(path);
  return out;
}

std::optional<RouteMatch> match(const RouteSpec& spec, std::string_view path) {
  const std::vector<std::string_view> t = segments(spec.path), p = segments(path);
  if (t.size() != p.size() || p.empty()) return std::nullopt;
  RouteMatch m{&spec, std::nullopt};
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] == kIdSegment) {
      m.id = parse_id(p[i]);
      if (!m.id) return std::nullopt;
    } else if (t[i] != p[i]) {
      return std::nullopt;
    }
  }
  return m;
}

}  // namespace

std::span<const RouteSpec> route_table() { return table(); }

std::optional<RouteMatch> match_route(std::string_view path) {
  for (const RouteSpec& spec : table())
    if (std::optional<RouteMatch> m = match(spec, path)) return m;
  return std::nullopt;
}

const Operation* find_operation(const RouteSpec& spec, boost::beast::http::verb method) {
  for (const Operation& op : spec.operations)
    if (op.method == method) return &op;
  return nullptr;
}

std::string allow_list(const RouteSpec& spec) {
  std::string out;
  for (const Operation& op : spec.operations) {
    if (!out.empty()) out += ", ";
    out += std::string(boost::beast::http::to_string(op.method));
  }
  return out;
}

}  // namespace physiod::api
