// The OpenAPI document (api/openapi.json, written by hand, served at
// GET /api/v1/openapi.json) against the router's route table (api/routes.h), and the table
// against the router's own answers: every route, method and status that one of them has
// and another lacks fails here, named. (Its validity as OpenAPI 3.1 is checked by an
// independent validator from npm: tests/web/openapi.test.mjs.)
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <tuple>

#include "api/openapi_document.h"
#include "api/router.h"
#include "api/routes.h"
#include "api/target.h"
#include "api/watch_hub.h"
#include "tests/api/fixed_backend.h"
#include "tests/support/temp_dir.h"

namespace physiod::api {
namespace {

using json = nlohmann::json;
using Triple = std::tuple<std::string, std::string, int>;  // path template, method (lower case), status

std::string lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(), [](unsigned char c) { return std::tolower(c); });
  return out;
}

std::string text(const Triple& t) {
  return std::to_string(std::get<2>(t)) + " on " + std::get<1>(t) + " " + std::get<0>(t);
}

std::set<Triple> of_document(const json& doc) {
  static const std::set<std::string> kMethods = {"get", "head", "post", "put", "delete", "patch", "options", "trace"};
  std::set<Triple> out;
  for (const auto& [path, item] : doc.at("paths").items())
    for (const auto& [key, op] : item.items()) {
      if (!kMethods.contains(key)) continue;
      for (const auto& [code, response] : op.at("responses").items()) out.insert({path, key, std::stoi(code)});
    }
  return out;
}

std::set<Triple> of_table() {
  std::set<Triple> out;
  for (const RouteSpec& spec : route_table())
    for (const Operation& op : spec.operations)
      for (http::status st : op.statuses)
        out.insert({std::string(spec.path), lower(http::to_string(op.method)), static_cast<int>(st)});
  return out;
}

// What `a` has and `b` lacks, one per line.
std::string lacking(const std::set<Triple>& a, const std::set<Triple>& b) {
  std::string out;
  for (const Triple& t : a)
    if (!b.contains(t)) out += "  " + text(t) + "\n";
  return out;
}

TEST(OpenApi, TheDocumentAndTheRouteTableHaveTheSameRoutesMethodsAndStatuses) {
  const json doc = json::parse(openapi_document());
  EXPECT_EQ(doc.at("openapi"), "3.1.0");
  const std::set<Triple> d = of_document(doc), t = of_table();
  EXPECT_EQ(lacking(d, t), "") << "in the document, not in the route table (api/routes.h)";
  EXPECT_EQ(lacking(t, d), "") << "in the route table, not in the document (api/openapi.json)";
  EXPECT_GE(t.size(), 20u);
  // The library serves the file of the source tree (built in at configure time).
  std::ifstream in(std::string(PHYSIOD_SOURCE_DIR) + "/api/openapi.json");
  std::ostringstream file;
  file << in.rdbuf();
  EXPECT_EQ(file.str(), openapi_document());
}

TEST(OpenApi, TheRouteTableMatchesPathsAndIds) {
  const auto id_of = [](std::string_view path) -> std::optional<std::int64_t> {
    const std::optional<RouteMatch> m = match_route(path);
    return m ? m->id : std::nullopt;
  };
  ASSERT_TRUE(match_route("/api/v1/sessions/42/stop"));
  EXPECT_EQ(match_route("/api/v1/sessions/42/stop")->spec->id, RouteId::session_stop);
  EXPECT_EQ(id_of("/api/v1/sessions/42"), 42);
  EXPECT_EQ(id_of("/api/v1/sessions/999999999999999999"), 999999999999999999);
  EXPECT_EQ(match_route("/api/v1/sessions")->spec->id, RouteId::sessions);
  for (const char* no : {"/api/v1/sessions/0", "/api/v1/sessions/-1", "/api/v1/sessions/1x", "/api/v1/sessions/",
                         "/api/v1/sessions/1000000000000000000", "/api/v1/sessions//stop", "/api/v1/sessions/1/stop/",
                         "/api/v1/health/", "/api/v1", "/", ""})
    EXPECT_FALSE(match_route(no)) << no;
}

// The router's answers, request by request, on a backend with one session at a time: each
// status must be one the table lists for the route and method, and at the end every status
// of the table must have been answered (101, the watch's upgrade, is the HTTP session's:
// tests/api/http_server_test.cpp). Every method a route lacks gets 405 and the table's
// Allow list.
class OpenApiWalk : public ::testing::Test {
 protected:
  OpenApiWalk() { test::write_file(dir_.path() / "index.html", "<h1>home</h1>"); }

  struct Ask {
    http::verb method;
    std::string target;
    std::string body;
    bool token = true;
    bool loopback = true;
    bool hub = true;
    bool unavailable = false;  // the store cannot answer (FixedBackend::unavailable)
    bool simulated = true;     // physiod --simulate (FixedBackend::simulated)
  };

  Response ask(const Ask& a) {
    backend_.unavailable = a.unavailable;
    backend_.simulated = a.simulated;
    Request req{a.method, a.target, 11};
    if (a.token) req.set(http::field::authorization, "Bearer " + access_.token);
    if (!a.body.empty()) {
      req.set(http::field::content_type, "application/json");
      req.body() = a.body;
    }
    req.prepare_payload();
    return route(req, RouteContext{backend_, files_, a.hub ? &hub_ : nullptr, &access_}, Caller{a.loopback});
  }

  test::TempDir dir_;
  FixedBackend backend_;
  StaticFiles files_{dir_.path()};
  WatchHub hub_{"{}"};
  AccessPolicy access_{"openapi-walk-token-0123456789", false};
};

TEST_F(OpenApiWalk, TheRouterAnswersWhatTheTableSays) {
  const std::string ann = R"({"athlete":{"name":"Ann","age_years":30}})";
  const std::string field = R"({"field_uT":50,"inclination_deg":60})";
  using verb = http::verb;
  std::vector<Ask> asks = {
      {verb::get, "/api/v1/health", ""},
      {verb::head, "/api/v1/health", ""},
      {verb::get, "/api/v1/health", "", false, false},
      {verb::head, "/api/v1/health", "", false, false},
      {verb::get, "/api/v1/watch", ""},
      {verb::get, "/api/v1/watch", "", true, true, false},
      {verb::get, "/api/v1/watch", "", false, false},
      {verb::get, "/api/v1/openapi.json", "", false, false},
      {verb::head, "/api/v1/openapi.json", "", false, false},
      // Calibrations, before any session: the procedure, then the stored ones (1: the
      // procedure's, 2: an import that failed its acceptance).
      {verb::get, "/api/v1/calibrations/procedure", ""},  // none ran: 404
      {verb::head, "/api/v1/calibrations/procedure", ""},
      {verb::post, "/api/v1/calibrations/procedure/skip", ""},  // none runs: 409
      {verb::post, "/api/v1/calibrations/procedure/retry", R"({"pose":3})"},
      {verb::post, "/api/v1/calibrations", field},
      {verb::post, "/api/v1/calibrations", field},  // one runs: 409
      {verb::post, "/api/v1/calibrations", R"({"field":50})"},
      {verb::post, "/api/v1/calibrations", R"({"hold_s":2})"},  // no field: 422
      {verb::post, "/api/v1/calibrations", "not json"},
      {verb::post, "/api/v1/calibrations", field, false},
      {verb::get, "/api/v1/calibrations/procedure", ""},
      {verb::head, "/api/v1/calibrations/procedure", ""},
      {verb::get, "/api/v1/calibrations/procedure", "", false},
      {verb::head, "/api/v1/calibrations/procedure", "", false},
      {verb::post, "/api/v1/calibrations/procedure/skip", ""},
      {verb::post, "/api/v1/calibrations/procedure/skip", "", false},
      {verb::post, "/api/v1/calibrations/procedure/retry", R"({"pose":3})"},
      {verb::post, "/api/v1/calibrations/procedure/retry", R"({"pose":13})"},
      {verb::post, "/api/v1/calibrations/procedure/retry", R"({"pose":"3"})"},
      {verb::post, "/api/v1/calibrations/procedure/retry", "3,"},
      {verb::post, "/api/v1/calibrations/procedure/retry", R"({"pose":3})", false},
      {verb::post, "/api/v1/calibrations/procedure/finish", ""},
      {verb::post, "/api/v1/calibrations/procedure/finish", ""},  // none runs: 409
      {verb::post, "/api/v1/calibrations/procedure/cancel", ""},  // none runs: 409
      {verb::post, "/api/v1/calibrations/procedure/finish", "", false},
      {verb::post, "/api/v1/calibrations/procedure/cancel", "", false},
      {verb::post, "/api/v1/calibrations", field},
      {verb::post, "/api/v1/calibrations/procedure/cancel", ""},
      {verb::get, "/api/v1/calibrations", ""},
      {verb::head, "/api/v1/calibrations", ""},
      {verb::get, "/api/v1/calibrations", "", false},
      {verb::head, "/api/v1/calibrations", "", false},
      {verb::post, "/api/v1/calibrations/import", R"({"sensor":"mag","quality":{"accepted":false}})"},
      {verb::post, "/api/v1/calibrations/import", R"({"G":[]})"},
      {verb::post, "/api/v1/calibrations/import", "[1]"},
      {verb::post, "/api/v1/calibrations/import", "x"},
      {verb::post, "/api/v1/calibrations/import", R"({"sensor":"mag"})", false},
      {verb::get, "/api/v1/calibrations/1", ""},
      {verb::head, "/api/v1/calibrations/1", ""},
      {verb::get, "/api/v1/calibrations/9", ""},
      {verb::head, "/api/v1/calibrations/9", ""},
      {verb::get, "/api/v1/calibrations/1", "", false},
      {verb::head, "/api/v1/calibrations/1", "", false},
      {verb::post, "/api/v1/calibrations/1/activate", ""},
      {verb::post, "/api/v1/calibrations/2/activate", ""},  // failed its acceptance: 422
      {verb::post, "/api/v1/calibrations/9/activate", ""},
      {verb::post, "/api/v1/calibrations/1/activate", "", false},
      {verb::put, "/api/v1/simulation/imu", R"({"up":[0,0,1],"heading_deg":30})"},
      {verb::put, "/api/v1/simulation/imu", R"({"up":[0,0,0]})"},
      {verb::put, "/api/v1/simulation/imu", R"({"up":[0,1]})"},
      {verb::put, "/api/v1/simulation/imu", "up"},
      {verb::put, "/api/v1/simulation/imu", R"({"up":[0,0,1]})", false},
      {verb::put, "/api/v1/simulation/imu", R"({"up":[0,0,1]})", true, true, true, false, false},
      {verb::delete_, "/api/v1/simulation/imu", ""},
      {verb::delete_, "/api/v1/simulation/imu", "", false},
      {verb::delete_, "/api/v1/simulation/imu", "", true, true, true, false, false},
      {verb::post, "/api/v1/sessions", ann},
      {verb::post, "/api/v1/calibrations", field},            // a session runs: 409
      {verb::post, "/api/v1/calibrations/1/activate", ""},    // a session runs: 409
      {verb::post, "/api/v1/sessions", ann},  // a second running session
      {verb::post, "/api/v1/sessions", R"({"athlete":{"age_years":30}})"},
      {verb::post, "/api/v1/sessions", ann, false},
      {verb::post, "/api/v1/sessions", "not json"},
      {verb::post, "/api/v1/sessions", R"({"athlete":{"name":"Ann","age_years":300}})"},
      {verb::get, "/api/v1/sessions?limit=5&athlete=Ann%20B", ""},
      {verb::head, "/api/v1/sessions", ""},
      {verb::get, "/api/v1/sessions?limit=0", ""},
      {verb::head, "/api/v1/sessions?from=yesterday", ""},
      {verb::get, "/api/v1/sessions", "", false},
      {verb::head, "/api/v1/sessions", "", false},
      {verb::get, "/api/v1/sessions/1", ""},
      {verb::head, "/api/v1/sessions/1", ""},
      {verb::get, "/api/v1/sessions/7", ""},
      {verb::head, "/api/v1/sessions/7", ""},
      {verb::get, "/api/v1/sessions/1", "", false},
      {verb::head, "/api/v1/sessions/1", "", false},
      {verb::post, "/api/v1/sessions/1/stop", ""},
      {verb::post, "/api/v1/sessions/1/stop", ""},  // no longer running
      {verb::post, "/api/v1/sessions/7/stop", ""},
      {verb::post, "/api/v1/sessions/1/stop", "", false},
      // Markers: session 2 runs (Cy's, athlete 2), session 1 is stopping until it is read.
      {verb::post, "/api/v1/sessions", R"({"athlete":{"name":"Cy","hr_max_bpm":190}})"},
      {verb::post, "/api/v1/sessions/2/markers", R"({"text":"changed staircase"})"},
      {verb::post, "/api/v1/sessions/1/markers", R"({"text":"felt dizzy"})"},  // stopping: 409
      {verb::get, "/api/v1/sessions/1/session.csv", ""},                       // stopping: 409
      {verb::head, "/api/v1/sessions/1/session.csv", ""},
      {verb::get, "/api/v1/sessions/1", ""},                                   // the stop is stored
      {verb::post, "/api/v1/sessions/1/markers", R"({"text":"felt dizzy"})"},  // finished, no t_s: 422
      {verb::post, "/api/v1/sessions/1/markers", R"({"text":"felt dizzy","t_s":30})"},
      {verb::post, "/api/v1/sessions/1/markers", R"({"text":"felt dizzy","at":30})"},  // unknown: 400
      {verb::post, "/api/v1/sessions/1/markers", "felt dizzy"},
      {verb::post, "/api/v1/sessions/9/markers", R"({"text":"x"})"},
      {verb::post, "/api/v1/sessions/1/markers", R"({"text":"x"})", false},
      {verb::get, "/api/v1/sessions/1/breaths.csv", ""},
      {verb::head, "/api/v1/sessions/1/breaths.csv", ""},
      {verb::get, "/api/v1/sessions/9/breaths.csv", ""},
      {verb::head, "/api/v1/sessions/9/breaths.csv", ""},
      {verb::get, "/api/v1/sessions/1/breaths.csv", "", false},
      {verb::head, "/api/v1/sessions/1/breaths.csv", "", false},
      {verb::get, "/api/v1/sessions/1/session.csv", ""},
      {verb::head, "/api/v1/sessions/1/session.csv", ""},
      {verb::get, "/api/v1/sessions/9/session.csv", ""},
      {verb::head, "/api/v1/sessions/9/session.csv", ""},
      {verb::get, "/api/v1/sessions/1/session.csv", "", false},
      {verb::head, "/api/v1/sessions/1/session.csv", "", false},
      {verb::get, "/api/v1/sessions/1/events", ""},
      {verb::head, "/api/v1/sessions/1/events", ""},
      {verb::get, "/api/v1/sessions/9/events", ""},
      {verb::head, "/api/v1/sessions/9/events", ""},
      {verb::get, "/api/v1/sessions/1/events", "", false},
      {verb::head, "/api/v1/sessions/1/events", "", false},
      {verb::get, "/api/v1/sessions/1/imu?format=ndjson", ""},
      {verb::head, "/api/v1/sessions/1/imu", ""},
      {verb::get, "/api/v1/sessions/1/imu?format=xml", ""},
      {verb::head, "/api/v1/sessions/1/imu?format=xml", ""},
      {verb::get, "/api/v1/sessions/9/imu", ""},
      {verb::head, "/api/v1/sessions/9/imu", ""},
      {verb::get, "/api/v1/sessions/1/imu", "", false},
      {verb::head, "/api/v1/sessions/1/imu", "", false},
      {verb::get, "/api/v1/sessions/1/models", ""},
      {verb::head, "/api/v1/sessions/1/models", ""},
      {verb::get, "/api/v1/sessions/9/models", ""},
      {verb::head, "/api/v1/sessions/9/models", ""},
      {verb::get, "/api/v1/sessions/1/models", "", false},
      {verb::head, "/api/v1/sessions/1/models", "", false},
      {verb::get, "/api/v1/sessions/1/models/vo2", ""},
      {verb::head, "/api/v1/sessions/1/models/vo2", ""},
      {verb::get, "/api/v1/sessions/9/models/vo2", ""},
      {verb::head, "/api/v1/sessions/9/models/vo2", ""},
      {verb::get, "/api/v1/sessions/1/models/vo2", "", false},
      {verb::head, "/api/v1/sessions/1/models/vo2", "", false},
      {verb::get, "/api/v1/sessions/1/models/vco2", ""},
      {verb::head, "/api/v1/sessions/1/models/vco2", ""},
      {verb::get, "/api/v1/sessions/9/models/vco2", ""},
      {verb::head, "/api/v1/sessions/9/models/vco2", ""},
      {verb::get, "/api/v1/sessions/1/models/vco2", "", false},
      {verb::head, "/api/v1/sessions/1/models/vco2", "", false},
      // Athletes: 1 is Ann (made by the first start), with a stopped session; 2 is Cy.
      {verb::post, "/api/v1/athletes", R"({"name":"Bea","birth_year":1990,"notes":"left-handed"})"},  // 3
      {verb::post, "/api/v1/athletes", R"({"name":"Bea","mass":60})"},
      {verb::post, "/api/v1/athletes", R"({"name":"Bea","mass_kg":600})"},
      {verb::post, "/api/v1/athletes", "Bea"},
      {verb::post, "/api/v1/athletes", R"({"name":"Bea"})", false},
      {verb::get, "/api/v1/athletes", ""},
      {verb::head, "/api/v1/athletes", ""},
      {verb::get, "/api/v1/athletes", "", false},
      {verb::head, "/api/v1/athletes", "", false},
      {verb::get, "/api/v1/athletes/3", ""},
      {verb::head, "/api/v1/athletes/3", ""},
      {verb::get, "/api/v1/athletes/9", ""},
      {verb::head, "/api/v1/athletes/9", ""},
      {verb::get, "/api/v1/athletes/3", "", false},
      {verb::head, "/api/v1/athletes/3", "", false},
      {verb::put, "/api/v1/athletes/3", R"({"name":"Bea","birth_year":1991})"},
      {verb::put, "/api/v1/athletes/3", R"({"birth_year":1991})"},
      {verb::put, "/api/v1/athletes/3", R"({"name":"Bea","birth_year":1800})"},
      {verb::put, "/api/v1/athletes/3", "["},
      {verb::put, "/api/v1/athletes/9", R"({"name":"Bea"})"},
      {verb::put, "/api/v1/athletes/3", R"({"name":"Bea"})", false},
      {verb::get, "/api/v1/athletes/1/export", ""},
      {verb::head, "/api/v1/athletes/1/export", ""},
      {verb::get, "/api/v1/athletes/9/export", ""},
      {verb::head, "/api/v1/athletes/9/export", ""},
      {verb::get, "/api/v1/athletes/1/export", "", false},
      {verb::head, "/api/v1/athletes/1/export", "", false},
      {verb::delete_, "/api/v1/athletes/1", ""},                // has a session: 409
      {verb::delete_, "/api/v1/athletes/1?cascade=yes", ""},    // 400
      {verb::delete_, "/api/v1/athletes/1", "", false},
      {verb::delete_, "/api/v1/sessions/2", ""},                // running: 409
      {verb::delete_, "/api/v1/sessions/1", "", false},
      {verb::delete_, "/api/v1/sessions/1", ""},                // 204
      {verb::delete_, "/api/v1/sessions/1", ""},                // 404
      {verb::delete_, "/api/v1/athletes/1?cascade=true", ""},   // 204
      {verb::delete_, "/api/v1/athletes/1", ""},                // 404
      {verb::delete_, "/api/v1/athletes/2?cascade=true", ""},   // Cy's session runs: 409
  };
  // Re-fits of the models: session 1 stopped, session 2 (Cy's) running.
  {
    const auto at = std::find_if(asks.begin(), asks.end(), [](const Ask& a) { return a.target == "/api/v1/sessions/1/breaths.csv"; });
    std::vector<Ask> refits;
    for (const char* output : {"vo2", "vco2"})
      for (verb v : {verb::get, verb::head})
        for (const char* query : {"?kernel=tc&order=100", "?kernel=xx", "?order=0", "?order=999", "?order=1500"}) {
          refits.push_back({v, "/api/v1/sessions/1/models/" + std::string(output) + query, ""});
          if (std::string_view(query) == "?kernel=xx") continue;
          refits.push_back({v, "/api/v1/sessions/2/models/" + std::string(output) + "?kernel=auto", ""});
        }
    asks.insert(at, refits.begin(), refits.end());
  }
  // Every route of the store with the store unavailable: 503 (with a body each accepts).
  for (const RouteSpec& spec : route_table())
    for (const Operation& op : spec.operations) {
      if (std::find(op.statuses.begin(), op.statuses.end(), http::status::service_unavailable) == op.statuses.end() ||
          spec.id == RouteId::watch)
        continue;
      std::string target(spec.path);
      if (const auto at = target.find("{id}"); at != std::string::npos) target.replace(at, 4, "1");
      std::string body;
      if (spec.id == RouteId::sessions) body = ann;
      if (spec.id == RouteId::session_markers) body = R"({"text":"x","t_s":1})";
      if (spec.id == RouteId::athletes || spec.id == RouteId::athlete) body = R"({"name":"Dee"})";
      if (spec.id == RouteId::calibrations) body = field;
      if (spec.id == RouteId::calibration_retry) body = R"({"pose":1})";
      if (spec.id == RouteId::calibration_import) body = R"({"sensor":"accel"})";
      if (op.method != verb::post && op.method != verb::put) body.clear();
      asks.push_back({op.method, target, body, true, true, true, true});
    }
  std::set<Triple> answered;
  for (const Ask& a : asks) {
    const Response r = ask(a);
    const std::string what = std::string(http::to_string(a.method)) + " " + a.target;
    const std::optional<Target> target = parse_target(a.target);
    ASSERT_TRUE(target) << what;
    const std::optional<RouteMatch> m = match_route(target->path);
    ASSERT_TRUE(m) << what;
    const Operation* op = find_operation(*m->spec, a.method);
    ASSERT_NE(op, nullptr) << what;
    EXPECT_TRUE(std::find(op->statuses.begin(), op->statuses.end(), r.result()) != op->statuses.end())
        << what << " answered " << r.result_int() << ", which the table does not list";
    answered.insert({std::string(m->spec->path), lower(http::to_string(a.method)), r.result_int()});
    if (a.unavailable) {
      EXPECT_EQ(r.result(), http::status::service_unavailable) << what;
      EXPECT_EQ(r[http::field::retry_after], "5") << what;
    }
    // Errors have the one shape, with their status (a HEAD has no body).
    if (r.result_int() >= 400 && a.method != verb::head) {
      const json body = json::parse(r.body(), nullptr, false);
      ASSERT_FALSE(body.is_discarded()) << what;
      EXPECT_EQ(body["error"]["status"], r.result_int()) << what;
      EXPECT_EQ(body["error"]["reason"], std::string(r.reason())) << what;
      EXPECT_TRUE(body["error"]["message"].is_string()) << what;
    }
  }
  std::set<Triple> expected = of_table();
  expected.erase({"/api/v1/watch", "get", 101});
  EXPECT_EQ(lacking(expected, answered), "") << "listed in the table, never answered by the walk";

  for (const RouteSpec& spec : route_table())
    for (verb v : {verb::get, verb::head, verb::post, verb::put, verb::delete_, verb::patch, verb::options}) {
      if (find_operation(spec, v)) continue;
      std::string target(spec.path);
      if (const auto at = target.find("{id}"); at != std::string::npos) target.replace(at, 4, "1");
      const Response r = ask({v, target, ""});
      EXPECT_EQ(r.result(), http::status::method_not_allowed) << http::to_string(v) << " " << target;
      EXPECT_EQ(r[http::field::allow], allow_list(spec)) << target;
    }
}

TEST_F(OpenApiWalk, TheDocumentIsServedToEveryCaller) {
  const Response r = ask({http::verb::get, "/api/v1/openapi.json", "", false, false});
  ASSERT_EQ(r.result(), http::status::ok);
  EXPECT_EQ(r[http::field::content_type], "application/json");
  EXPECT_EQ(r.body(), openapi_document());
  const Response head = ask({http::verb::head, "/api/v1/openapi.json", "", false, false});
  EXPECT_EQ(head.result(), http::status::ok);
  EXPECT_TRUE(head.body().empty());
  EXPECT_EQ(head[http::field::content_length], std::to_string(openapi_document().size()));
  // An unknown route under /api/ is 404 in the one error shape.
  const Response none = ask({http::verb::get, "/api/v1/nothing", ""});
  EXPECT_EQ(none.result(), http::status::not_found);
  EXPECT_EQ(json::parse(none.body())["error"]["status"], 404);
}

}  // namespace
}  // namespace physiod::api
