// Routing: the REST API's routes (the table of routes.h) and the static dashboard files.
#include "api/router.h"

#include <boost/beast/websocket/rfc6455.hpp>
#include <charconv>
#include <fstream>
#include <sstream>

#include "api/athlete_json.h"
#include "api/body_fields.h"
#include "api/calibration_procedure_json.h"
#include "api/json_mapping.h"
#include "api/openapi_document.h"
#include "api/routes.h"
#include "api/session_json.h"
#include "api/target.h"
#include "model/identification/kernel.h"

namespace physiod::api {
namespace {

constexpr std::string_view kRealm = "physiod";
constexpr int kRetryAfterS = 5;  // 503's Retry-After, s
// 429's while a re-fit runs: one is bounded to 10 s (backend.h refit_model).
constexpr int kRefitRetryAfterS = 10;

bool is_read(const Request& req) { return req.method() == http::verb::get || req.method() == http::verb::head; }

Response method_not_allowed(const Request& req, std::string_view allow) {
  Response res = error_response(http::status::method_not_allowed,
                                "method " + std::string(req.method_string()) + " not allowed here",
                                req.version(), req.keep_alive());
  res.set(http::field::allow, allow);
  return res;
}

Response serve_file(const Request& req, const StaticFiles& files, const std::string& path) {
  const StaticFile f = files.lookup(path);
  if (f.status == FileLookup::forbidden)
    return error_response(http::status::forbidden, "path not allowed", req.version(), req.keep_alive());
  if (f.status == FileLookup::not_found)
    return error_response(http::status::not_found, "no such file: " + path, req.version(), req.keep_alive());
  std::ifstream in(f.path, std::ios::binary);
  std::ostringstream body;
  body << in.rdbuf();
  if (!in && !in.eof())
    return error_response(http::status::internal_server_error, "cannot read file", req.version(), req.keep_alive());
  Response res{http::status::ok, req.version()};
  res.set(http::field::content_type, f.content_type);
  res.set(http::field::cache_control, "no-cache");
  res.keep_alive(req.keep_alive());
  res.body() = std::move(body).str();
  res.prepare_payload();
  return res;
}

http::status status_of(Outcome o) {
  switch (o) {
    case Outcome::ok: return http::status::ok;
    case Outcome::created: return http::status::created;
    case Outcome::deleted: return http::status::no_content;
    case Outcome::unprocessable: return http::status::unprocessable_entity;
    case Outcome::bad_request: return http::status::bad_request;
    case Outcome::not_found: return http::status::not_found;
    case Outcome::conflict: return http::status::conflict;
    case Outcome::too_many_requests: return http::status::too_many_requests;
  }
  return http::status::internal_server_error;
}

Response no_content(const Request& req) {
  Response res{http::status::no_content, req.version()};
  res.keep_alive(req.keep_alive());
  return res;
}

// A reply of the backend: its value as JSON, 204 for a deletion, else the error it gives.
template <class Value>
Response reply_response(const Request& req, Outcome outcome, const std::string& message, const std::optional<Value>& v) {
  if (outcome == Outcome::deleted) return no_content(req);
  if (!v) return error_response(status_of(outcome), message, req.version(), req.keep_alive());
  return json_response(status_of(outcome), to_json(*v), req.version(), req.keep_alive());
}

Response session_response(const Request& req, const SessionReply& r) {
  return reply_response(req, r.outcome, r.message, r.session);
}
Response athlete_response(const Request& req, const AthleteReply& r) {
  return reply_response(req, r.outcome, r.message, r.athlete);
}

Response calibration_response(const Request& req, const CalibrationReply& r) {
  return reply_response(req, r.outcome, r.message, r.calibration);
}
Response procedure_response(const Request& req, const ProcedureReply& r) {
  if (!r.procedure) return error_response(status_of(r.outcome), r.message, req.version(), req.keep_alive());
  return json_response(status_of(r.outcome), nlohmann::json(procedure_json(*r.procedure)), req.version(),
                       req.keep_alive());
}
Response simulation_response(const Request& req, const SimulationReply& r) {
  if (r.outcome != Outcome::ok) return error_response(status_of(r.outcome), r.message, req.version(), req.keep_alive());
  return json_response(http::status::ok, nlohmann::json{{"message", r.message}}, req.version(), req.keep_alive());
}

// The session's state beside a session's export: a running session's is what is stored so far.
constexpr std::string_view kSessionStateHeader = "Physiod-Session-State";

template <class Message>
void set_download_headers(Message& res, const std::string& content_type, const std::string& filename,
                          const std::optional<std::string>& session_state) {
  res.set(http::field::content_type, content_type);
  // RFC 6266: a download with its file name (ASCII: the backend names it from ids).
  res.set(http::field::content_disposition, "attachment; filename=\"" + filename + "\"");
  if (session_state) res.set(kSessionStateHeader, *session_state);
  res.set(http::field::cache_control, "no-store");  // health data: not kept by caches
}

Response export_response(const Request& req, const ExportReply& r) {
  if (r.outcome == Outcome::too_many_requests) {
    Response res = error_response(status_of(r.outcome), r.message, req.version(), req.keep_alive());
    res.set(http::field::retry_after, std::to_string(kRefitRetryAfterS));
    return res;
  }
  if (r.outcome != Outcome::ok) return error_response(status_of(r.outcome), r.message, req.version(), req.keep_alive());
  Response res{http::status::ok, req.version()};
  set_download_headers(res, r.content_type, r.filename, r.session_state);
  res.keep_alive(req.keep_alive());
  res.body() = r.body;
  res.prepare_payload();
  return res;
}

// 415 unless the request says (or its body is) JSON.
std::optional<Response> refuse_non_json(const Request& req) {
  if (is_json_content_type(req[http::field::content_type])) return std::nullopt;
  return error_response(http::status::unsupported_media_type,
                        "the body must be application/json (got Content-Type " +
                            std::string(req[http::field::content_type]) + ")",
                        req.version(), req.keep_alive());
}

Response body_error(const Request& req, const BodyError& e) {
  return error_response(e.status, e.message, req.version(), req.keep_alive());
}

// GET /api/v1/sessions/{id}/imu's query: format csv (default) or ndjson.
std::variant<ImuFormat, BodyError> parse_imu_format(std::string_view query) {
  const std::optional<std::string_view> v = raw_query_parameter(query, "format");
  if (!v || *v == "csv") return ImuFormat::csv;
  if (*v == "ndjson") return ImuFormat::ndjson;
  return BodyError{http::status::bad_request, "query parameter format must be csv or ndjson"};
}

// The streamed export's head, or the error that answers it.
std::variant<StreamedExport, Response> imu_export(const Request& req, std::int64_t id, std::string_view query,
                                                  const RouteContext& ctx) {
  const auto format = parse_imu_format(query);
  if (const BodyError* e = std::get_if<BodyError>(&format)) return body_error(req, *e);
  StreamedExport s = ctx.backend.export_imu(id, std::get<ImuFormat>(format));
  if (s.outcome != Outcome::ok) return error_response(status_of(s.outcome), s.message, req.version(), req.keep_alive());
  return s;
}

// GET .../models/{output}: ?kernel and ?order ask for a re-fit (none: the stored model).
constexpr int kMaxRefitOrder = 2000;  // lags: 33 min of the 1-s grid, beyond any session
std::variant<std::optional<RefitRequest>, BodyError> parse_refit(std::string_view query, ModelOutput output) {
  const std::optional<std::string_view> kernel = raw_query_parameter(query, "kernel");
  const std::optional<std::string_view> order = raw_query_parameter(query, "order");
  if (!kernel && !order) return std::optional<RefitRequest>{};
  RefitRequest r;
  r.output = output;
  if (kernel) {
    if (*kernel != "auto" && !identification::parse_kernel(*kernel))
      return BodyError{http::status::bad_request, "query parameter kernel must be tc, ss, dc, di or auto"};
    r.kernel = std::string(*kernel);
  }
  if (order) {
    int n = 0;
    const auto [end, ec] = std::from_chars(order->data(), order->data() + order->size(), n);
    if (ec != std::errc() || end != order->data() + order->size() || n < 1 || n > kMaxRefitOrder)
      return BodyError{http::status::bad_request,
                       "query parameter order must be a whole number from 1 to " + std::to_string(kMaxRefitOrder)};
    r.order = n;
  }
  return std::optional<RefitRequest>(r);
}

Response model_response(const Request& req, std::int64_t id, ModelOutput output, std::string_view query,
                        const RouteContext& ctx) {
  const auto refit = parse_refit(query, output);
  if (const BodyError* e = std::get_if<BodyError>(&refit)) return body_error(req, *e);
  if (const auto& r = std::get<std::optional<RefitRequest>>(refit)) return export_response(req, ctx.backend.refit_model(id, *r));
  return export_response(req, ctx.backend.export_session(id, output == ModelOutput::vo2 ? SessionExport::vo2_model
                                                                                       : SessionExport::vco2_model));
}

// DELETE /api/v1/athletes/{id}: ?cascade=true erases their sessions too; false or absent does not.
std::variant<bool, BodyError> parse_cascade(std::string_view query) {
  const std::optional<std::string_view> v = raw_query_parameter(query, "cascade");
  if (!v || *v == "false") return false;
  if (*v == "true") return true;
  return BodyError{http::status::bad_request, "query parameter cascade must be true or false"};
}

Response openapi_response(const Request& req) {
  Response res{http::status::ok, req.version()};
  res.set(http::field::content_type, "application/json");
  res.keep_alive(req.keep_alive());
  res.body() = std::string(openapi_document());
  res.prepare_payload();
  return res;
}

// A matched route whose table entry takes the request's method (routes.h).
Response dispatch(const Request& req, const RouteMatch& m, std::string_view target_query, const RouteContext& ctx) {
  switch (m.spec->id) {
    case RouteId::health:
      return json_response(http::status::ok, to_json(ctx.backend.health()), req.version(), req.keep_alive());
    case RouteId::watch: {
      if (!ctx.watch)
        return error_response(http::status::service_unavailable, "the watch is not running", req.version(),
                              req.keep_alive());
      Response r = error_response(http::status::upgrade_required,
                                  "a WebSocket endpoint: connect with 'Upgrade: websocket'", req.version(),
                                  req.keep_alive());
      r.set(http::field::upgrade, "websocket");
      return r;
    }
    case RouteId::openapi: return openapi_response(req);
    case RouteId::sessions: {
      if (is_read(req)) {
        const auto query = parse_session_query(target_query);
        if (const BodyError* error = std::get_if<BodyError>(&query))
          return error_response(error->status, error->message, req.version(), req.keep_alive());
        return json_response(http::status::ok, to_json(ctx.backend.sessions(std::get<SessionQuery>(query))),
                             req.version(), req.keep_alive());
      }
      if (std::optional<Response> refused = refuse_non_json(req)) return std::move(*refused);
      const auto parsed = parse_session_start(req.body());
      if (const BodyError* error = std::get_if<BodyError>(&parsed)) return body_error(req, *error);
      return session_response(req, ctx.backend.start_session(std::get<SessionStart>(parsed)));
    }
    case RouteId::session:
      if (req.method() == http::verb::delete_) return session_response(req, ctx.backend.delete_session(*m.id));
      return session_response(req, ctx.backend.session(*m.id));
    case RouteId::session_stop: return session_response(req, ctx.backend.stop_session(*m.id));
    case RouteId::session_markers: {
      if (std::optional<Response> refused = refuse_non_json(req)) return std::move(*refused);
      const auto parsed = parse_marker(req.body());
      if (const BodyError* error = std::get_if<BodyError>(&parsed)) return body_error(req, *error);
      const MarkerReply r = ctx.backend.add_marker(*m.id, std::get<MarkerRequest>(parsed));
      return reply_response(req, r.outcome, r.message, r.marker);
    }
    case RouteId::session_breaths_csv:
      return export_response(req, ctx.backend.export_session(*m.id, SessionExport::breaths_csv));
    case RouteId::session_grid_csv:
      return export_response(req, ctx.backend.export_session(*m.id, SessionExport::session_csv));
    case RouteId::session_events: return export_response(req, ctx.backend.export_session(*m.id, SessionExport::events));
    case RouteId::session_imu: {
      auto s = imu_export(req, *m.id, target_query, ctx);
      if (Response* refused = std::get_if<Response>(&s)) return std::move(*refused);
      StreamedExport& e = std::get<StreamedExport>(s);
      Response res{http::status::ok, req.version()};
      set_download_headers(res, e.content_type, e.filename, e.session_state);
      res.keep_alive(req.keep_alive());
      if (req.method() == http::verb::get)
        while (std::optional<std::string> piece = e.next()) res.body() += *piece;
      res.prepare_payload();
      return res;
    }
    case RouteId::session_models: return export_response(req, ctx.backend.export_session(*m.id, SessionExport::models));
    case RouteId::session_model_vo2: return model_response(req, *m.id, ModelOutput::vo2, target_query, ctx);
    case RouteId::session_model_vco2: return model_response(req, *m.id, ModelOutput::vco2, target_query, ctx);
    case RouteId::athletes: {
      if (is_read(req)) return json_response(http::status::ok, to_json(ctx.backend.athletes()), req.version(), req.keep_alive());
      if (std::optional<Response> refused = refuse_non_json(req)) return std::move(*refused);
      const auto parsed = parse_athlete_body(req.body());
      if (const BodyError* error = std::get_if<BodyError>(&parsed)) return body_error(req, *error);
      return athlete_response(req, ctx.backend.create_athlete(std::get<AthleteFields>(parsed)));
    }
    case RouteId::athlete: {
      if (is_read(req)) return athlete_response(req, ctx.backend.athlete(*m.id));
      if (req.method() == http::verb::delete_) {
        const auto cascade = parse_cascade(target_query);
        if (const BodyError* error = std::get_if<BodyError>(&cascade)) return body_error(req, *error);
        return athlete_response(req, ctx.backend.delete_athlete(*m.id, std::get<bool>(cascade)));
      }
      if (std::optional<Response> refused = refuse_non_json(req)) return std::move(*refused);
      const auto parsed = parse_athlete_body(req.body());
      if (const BodyError* error = std::get_if<BodyError>(&parsed)) return body_error(req, *error);
      return athlete_response(req, ctx.backend.update_athlete(*m.id, std::get<AthleteFields>(parsed)));
    }
    case RouteId::athlete_export: return export_response(req, ctx.backend.export_athlete(*m.id));
    case RouteId::calibrations: {
      if (is_read(req))
        return json_response(http::status::ok, to_json(ctx.backend.calibrations()), req.version(), req.keep_alive());
      if (std::optional<Response> refused = refuse_non_json(req)) return std::move(*refused);
      const auto parsed = parse_procedure_request(req.body());
      if (const BodyError* error = std::get_if<BodyError>(&parsed)) return body_error(req, *error);
      return procedure_response(req, ctx.backend.start_calibration(std::get<ProcedureRequest>(parsed)));
    }
    case RouteId::calibration_procedure: return procedure_response(req, ctx.backend.calibration_procedure());
    case RouteId::calibration_skip:
      return procedure_response(req, ctx.backend.command_calibration(ProcedureCommand::skip, std::nullopt));
    case RouteId::calibration_retry: {
      if (std::optional<Response> refused = refuse_non_json(req)) return std::move(*refused);
      const auto pose = parse_retry_pose(req.body());
      if (const BodyError* error = std::get_if<BodyError>(&pose)) return body_error(req, *error);
      return procedure_response(req, ctx.backend.command_calibration(ProcedureCommand::retry, std::get<int>(pose)));
    }
    case RouteId::calibration_cancel:
      return procedure_response(req, ctx.backend.command_calibration(ProcedureCommand::cancel, std::nullopt));
    case RouteId::calibration_finish:
      return procedure_response(req, ctx.backend.command_calibration(ProcedureCommand::finish, std::nullopt));
    case RouteId::calibration_import: {
      if (std::optional<Response> refused = refuse_non_json(req)) return std::move(*refused);
      const auto object = parse_body_object(req.body());
      if (const BodyError* error = std::get_if<BodyError>(&object)) return body_error(req, *error);
      return calibration_response(req, ctx.backend.import_calibration(req.body()));
    }
    case RouteId::calibration: return calibration_response(req, ctx.backend.calibration(*m.id));
    case RouteId::calibration_activate: return calibration_response(req, ctx.backend.activate_calibration(*m.id));
    case RouteId::simulation_imu: {
      if (req.method() == http::verb::delete_) return simulation_response(req, ctx.backend.hold_simulated_imu(std::nullopt));
      if (std::optional<Response> refused = refuse_non_json(req)) return std::move(*refused);
      const auto pose = parse_simulated_pose(req.body());
      if (const BodyError* error = std::get_if<BodyError>(&pose)) return body_error(req, *error);
      return simulation_response(req, ctx.backend.hold_simulated_imu(std::get<SimulatedPose>(pose)));
    }
  }
  return error_response(http::status::internal_server_error, "unrouted", req.version(), req.keep_alive());
}

}  // namespace

bool is_refit_request(const Request& req) {
  if (!is_read(req)) return false;
  const auto target = parse_target(req.target());
  if (!target) return false;
  const std::optional<RouteMatch> m = match_route(target->path);
  if (!m || (m->spec->id != RouteId::session_model_vo2 && m->spec->id != RouteId::session_model_vco2)) return false;
  return raw_query_parameter(target->query, "kernel") || raw_query_parameter(target->query, "order");
}

bool is_watch_upgrade(const Request& req) {
  const auto target = parse_target(req.target());
  return target && target->path == kWatchPath && boost::beast::websocket::is_upgrade(req);
}

std::optional<Response> access_refusal(const Request& req, const RouteContext& ctx, const Caller& caller) {
  const auto target = parse_target(req.target());
  if (!target) return std::nullopt;  // route() answers 400; the handshake is refused by is_watch_upgrade()
  static const AccessPolicy kNone;
  const AccessDecision d = authorize({req.method(), target->path, target->query, req[http::field::authorization],
                                      caller.loopback},
                                     ctx.access ? *ctx.access : kNone);
  if (d.verdict == AccessVerdict::allowed) return std::nullopt;
  Response res = error_response(http::status::unauthorized, d.message, req.version(), req.keep_alive());
  // RFC 6750 section 3: the scheme and realm always; error="invalid_token" when a token
  // was presented and is wrong (section 3.1: none when the request had no credentials).
  std::string challenge = "Bearer realm=\"" + std::string(kRealm) + "\"";
  if (d.verdict == AccessVerdict::wrong_token) challenge += ", error=\"invalid_token\"";
  res.set(http::field::www_authenticate, challenge);
  return res;
}

std::optional<StreamedAnswer> streamed_route(const Request& req, const RouteContext& ctx, const Caller& caller) {
  if (req.method() != http::verb::get) return std::nullopt;
  const auto target = parse_target(req.target());
  if (!target) return std::nullopt;
  const std::optional<RouteMatch> m = match_route(target->path);
  if (!m || m->spec->id != RouteId::session_imu) return std::nullopt;
  if (access_refusal(req, ctx, caller)) return std::nullopt;
  try {
    auto s = imu_export(req, *m->id, target->query, ctx);
    StreamedExport* e = std::get_if<StreamedExport>(&s);
    if (!e) return std::nullopt;
    StreamedAnswer a{StreamHead{http::status::ok, req.version()}, std::move(e->next)};
    set_download_headers(a.head, e->content_type, e->filename, e->session_state);
    a.head.keep_alive(req.keep_alive());
    a.head.chunked(true);
    return a;
  } catch (const Unavailable&) {
    return std::nullopt;  // route() answers the 503
  }
}

Response route(const Request& req, const RouteContext& ctx, const Caller& caller) {
  Response res = [&]() -> Response {
    const auto target = parse_target(req.target());
    if (!target)
      return error_response(http::status::bad_request, "malformed request target: " + std::string(kTargetRule),
                            req.version(), false);
    if (std::optional<Response> refused = access_refusal(req, ctx, caller)) return std::move(*refused);
    const std::string& path = target->path;
    if (const std::optional<RouteMatch> m = match_route(path)) {
      if (!find_operation(*m->spec, req.method())) return method_not_allowed(req, allow_list(*m->spec));
      try {
        return dispatch(req, *m, target->query, ctx);
      } catch (const Unavailable& e) {
        Response res = error_response(http::status::service_unavailable, e.what(), req.version(), req.keep_alive());
        // RFC 9110 section 10.2.3: when to ask again. A lock another process holds (a
        // backup, an operator's sqlite3) lasts seconds; a full disk until it is cleared.
        res.set(http::field::retry_after, std::to_string(kRetryAfterS));
        return res;
      }
    }
    if (path.starts_with(kApiPrefix))
      return error_response(http::status::not_found, "no such endpoint: " + path, req.version(), req.keep_alive());
    if (!is_read(req)) return method_not_allowed(req, "GET, HEAD");
    return serve_file(req, ctx.files, path);
  }();

  // A HEAD response has no body (RFC 9110 section 9.3.2), errors included.
  if (req.method() == http::verb::head) {
    const auto length = res.body().size();
    res.body().clear();
    res.content_length(length);
  }
  return res;
}

}  // namespace physiod::api
