// Routing: the REST API's routes (the table of routes.h) and the static dashboard files.
#include "api/router.h"

#include <boost/beast/websocket/rfc6455.hpp>
#include <fstream>
#include <sstream>

#include "api/json_mapping.h"
#include "api/openapi_document.h"
#include "api/routes.h"
#include "api/session_json.h"
#include "api/target.h"

namespace physiod::api {
namespace {

constexpr std::string_view kRealm = "physiod";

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

http::status status_of(SessionOutcome o) {
  switch (o) {
    case SessionOutcome::ok: return http::status::ok;
    case SessionOutcome::created: return http::status::created;
    case SessionOutcome::bad_request: return http::status::bad_request;
    case SessionOutcome::not_found: return http::status::not_found;
    case SessionOutcome::conflict: return http::status::conflict;
  }
  return http::status::internal_server_error;
}

Response session_response(const Request& req, const SessionReply& r) {
  if (!r.session) return error_response(status_of(r.outcome), r.message, req.version(), req.keep_alive());
  return json_response(status_of(r.outcome), to_json(*r.session), req.version(), req.keep_alive());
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
      if (!is_json_content_type(req[http::field::content_type]))
        return error_response(http::status::unsupported_media_type,
                              "the body must be application/json (got Content-Type " +
                                  std::string(req[http::field::content_type]) + ")",
                              req.version(), req.keep_alive());
      const auto parsed = parse_session_start(req.body());
      if (const BodyError* error = std::get_if<BodyError>(&parsed))
        return error_response(error->status, error->message, req.version(), req.keep_alive());
      return session_response(req, ctx.backend.start_session(std::get<SessionStart>(parsed)));
    }
    case RouteId::session: return session_response(req, ctx.backend.session(*m.id));
    case RouteId::session_stop: return session_response(req, ctx.backend.stop_session(*m.id));
  }
  return error_response(http::status::internal_server_error, "unrouted", req.version(), req.keep_alive());
}

}  // namespace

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
      return dispatch(req, *m, target->query, ctx);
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
