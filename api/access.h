// Who may do what: a pure function from a request (its method, path, query, Authorization
// header) and the caller (loopback or not) to allowed or refused, for the router and the
// watch's handshake. No clock, no I/O: tested table by table (tests/api/access_test.cpp).
//
// - The dashboard's static files are open: the page must load to read its token. So is
//   the OpenAPI document (it describes the routes and holds no data).
// - The live watch and health are live reads: open from loopback (the gateway itself),
//   or from anywhere when AccessPolicy::open_read; else they need the token.
// - Every other /api/ route needs the token: every write, and every read of stored data
//   (a session's record names an athlete with age, HRmax and mass: health data), so an
//   export route added later is protected without being listed here.
// The token comes as "Authorization: Bearer TOKEN" (RFC 6750 section 2.1), or, on a GET
// or HEAD only (the watch's handshake, a download link), as a `token` query parameter
// (RFC 6750 section 2.3); a write's URL must not carry it (URLs end up in histories and
// proxies' logs). When a header is sent, it is the one checked.
#pragma once

#include <boost/beast/http/verb.hpp>
#include <string>
#include <string_view>

namespace physiod::api {

// What the server is told to enforce. The daemon replaces `token` on SIGHUP, on the
// thread that serves requests (its only reader).
struct AccessPolicy {
  std::string token;       // empty: every route that needs the token is refused
  bool open_read = false;  // the watch and health readable without the token from any peer
};

// What a route needs (see the rules above).
enum class AccessNeed { open, live_read, token };
AccessNeed access_need(std::string_view path);

struct AccessRequest {
  boost::beast::http::verb method = boost::beast::http::verb::get;
  std::string_view path;           // decoded (target.h)
  std::string_view query;          // raw, without '?'
  std::string_view authorization;  // the Authorization header's value; empty: none
  bool peer_loopback = false;      // the connection comes from 127.0.0.0/8 or ::1 (peer.h)
};

enum class AccessVerdict { allowed, no_token, wrong_token };

struct AccessDecision {
  AccessVerdict verdict = AccessVerdict::allowed;
  std::string message;  // for the 401 body and the log line: never the token
};

AccessDecision authorize(const AccessRequest& request, const AccessPolicy& policy);

}  // namespace physiod::api
