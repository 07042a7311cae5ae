// Routing as a pure function: health, the watch endpoint, static files, traversal
// refusals, 404, 405.
#include "api/router.h"

#include "api/watch_hub.h"

#include <gtest/gtest.h>

#include "tests/api/fixed_backend.h"
#include "tests/support/temp_dir.h"

namespace physiod::api {
namespace {

namespace fs = std::filesystem;
using physiod::test::TempDir;
using physiod::test::write_file;

class RouterTest : public ::testing::Test {
 protected:
  RouterTest() {
    fs::create_directories(dir_ / "web" / "sub");
    write_file(dir_ / "web" / "index.html", "<h1>home</h1>");
    write_file(dir_ / "web" / "app.js", "let x = 1;");
    write_file(dir_ / "web" / "sub" / "index.html", "sub");
    write_file(dir_ / "secret.txt", "SECRET");
    fs::create_symlink(dir_ / "secret.txt", dir_ / "web" / "leak.txt");
    fs::create_directory_symlink("/etc", dir_ / "web" / "etc");
  }
  // With the token: the routes' own statuses (access itself: RouterAccess below).
  Response get(const std::string& target, http::verb verb = http::verb::get) {
    Request req{verb, target, 11};
    req.set(http::field::authorization, "Bearer " + access_.token);
    return route(req, ctx(), kLocal);
  }
  RouteContext ctx(WatchHub* hub = nullptr) { return RouteContext{backend_, files_, hub, &access_}; }
  static constexpr Caller kLocal{true};
  TempDir dir_;
  FixedBackend backend_;
  StaticFiles files_{dir_ / "web"};
  AccessPolicy access_{"router-test-token-0123456789", false};
};

TEST_F(RouterTest, HealthIsJson) {
  const Response r = get("/api/v1/health");
  EXPECT_EQ(r.result(), http::status::ok);
  EXPECT_EQ(r[http::field::content_type], "application/json");
  const auto j = nlohmann::json::parse(r.body());
  EXPECT_EQ(j["version"], "9.9.9");
  EXPECT_EQ(j["database"]["journal_mode"], "wal");
  EXPECT_EQ(j["devices"][1]["state"], "reconnecting");
  EXPECT_EQ(j["status"], "ok");
}

TEST_F(RouterTest, SessionRoutesStartStopAndRefuseWithReasons) {
  const auto post = [&](const std::string& target, const std::string& body) {
    Request req{http::verb::post, target, 11};
    req.set(http::field::authorization, "Bearer " + access_.token);
    req.body() = body;
    req.prepare_payload();
    return route(req, ctx(), kLocal);
  };
  const std::string ann = R"({"athlete":{"name":"Ann","age_years":30}})";
  Response r = post("/api/v1/sessions", ann);
  ASSERT_EQ(r.result(), http::status::created) << r.body();
  EXPECT_EQ(nlohmann::json::parse(r.body())["id"], 1);
  EXPECT_EQ(nlohmann::json::parse(r.body())["athlete"]["age_years"], 30.0);
  // One at a time: the second start names the running one.
  r = post("/api/v1/sessions", ann);
  EXPECT_EQ(r.result(), http::status::conflict);
  EXPECT_NE(r.body().find("session 1 is running"), std::string::npos) << r.body();
  EXPECT_EQ(get("/api/v1/sessions/1").result(), http::status::ok);
  EXPECT_EQ(get("/api/v1/sessions/7").result(), http::status::not_found);
  EXPECT_EQ(get("/api/v1/sessions/1/stop").result(), http::status::method_not_allowed);
  EXPECT_EQ(post("/api/v1/sessions/9/stop", "").result(), http::status::not_found);
  r = post("/api/v1/sessions/1/stop", "");
  ASSERT_EQ(r.result(), http::status::ok) << r.body();
  EXPECT_EQ(nlohmann::json::parse(r.body())["state"], "stopped");
  // Stop without a running session.
  r = post("/api/v1/sessions/1/stop", "");
  EXPECT_EQ(r.result(), http::status::conflict);
  EXPECT_NE(r.body().find("not running"), std::string::npos) << r.body();
  // Bad bodies: each says which member and why, with its status: 415 not JSON (bytes
  // that are not UTF-8 make no JSON string), 400 not the shape, 422 out of range.
  for (const auto& [body, status, needle] : std::vector<std::tuple<std::string, http::status, std::string>>{
           {"not json", http::status::unsupported_media_type, "not JSON"},
           {"{\"athlete\":{\"name\":\"\xff\",\"age_years\":30}}", http::status::unsupported_media_type, "not JSON"},
           {"[1]", http::status::bad_request, "JSON object"},
           {R"({"athlete":{"age_years":30}})", http::status::bad_request, "athlete.name"},
           {R"({"athlete":{"name":"Ann"}})", http::status::bad_request, "athlete.birth_year or athlete.hr_max_bpm"},
           // Unknown members are refused by name, not ignored (a misspelt mass would be lost).
           {R"({"athlete":{"name":"Ann","age_years":30,"mass":60}})", http::status::bad_request,
            "unknown field athlete.mass (known: name, birth_year"},
           {R"({"athlete":{"name":"Ann","age_years":30},"speed":2})", http::status::bad_request, "unknown field speed"},
           {R"({"athlete":{"name":"Ann","age_years":30},"athlete_id":3})", http::status::bad_request, "not both"},
           {R"({"athlete_id":"3"})", http::status::bad_request, "athlete_id must be"},
           {R"({"athlete":{"name":"Ann","age_years":30,"birth_year":1990}})", http::status::unprocessable_entity,
            "both given"},
           {R"({"athlete":{"name":"Ann","birth_year":1990.5}})", http::status::bad_request, "whole number"},
           {R"({"athlete_id":99})", http::status::unprocessable_entity, "no athlete 99"},
           {R"({"athlete":{"name":"Ann","age_years":30,"mass_kg":"heavy"}})", http::status::bad_request,
            "athlete.mass_kg must be a number"},
           {R"({"athlete":{"name":"Ann","age_years":300}})", http::status::unprocessable_entity,
            "athlete.age_years must lie in [10, 100] (got 300)"},
           {R"({"athlete":{"name":"","age_years":30}})", http::status::unprocessable_entity, "athlete.name must be 1 to"},
       }) {
    SCOPED_TRACE(body);
    r = post("/api/v1/sessions", body);
    EXPECT_EQ(r.result(), status);
    EXPECT_NE(r.body().find(needle), std::string::npos) << r.body();
  }
  // A Content-Type that is not JSON: 415 whatever the body; JSON types, with parameters or
  // in any case, pass (to the running session's 409).
  ASSERT_EQ(post("/api/v1/sessions", ann).result(), http::status::created);
  for (const auto& [type, status] : std::vector<std::pair<std::string, http::status>>{
           {"text/plain", http::status::unsupported_media_type},
           {"application/x-www-form-urlencoded", http::status::unsupported_media_type},
           {"Application/JSON; charset=utf-8", http::status::conflict},
           {"application/merge-patch+json", http::status::conflict}}) {
    Request req{http::verb::post, "/api/v1/sessions", 11};
    req.set(http::field::authorization, "Bearer " + access_.token);
    req.set(http::field::content_type, type);
    req.body() = ann;
    req.prepare_payload();
    EXPECT_EQ(route(req, ctx(), kLocal).result(), status) << type;
  }
  // The list: the running session and the stopped one, newest first, and no next page.
  r = get("/api/v1/sessions");
  ASSERT_EQ(r.result(), http::status::ok) << r.body();
  const nlohmann::json list = nlohmann::json::parse(r.body());
  ASSERT_EQ(list["sessions"].size(), 2u);
  EXPECT_EQ(list["sessions"][0]["id"], 2);
  EXPECT_TRUE(list["next_before"].is_null());
  EXPECT_EQ(nlohmann::json::parse(get("/api/v1/sessions?before=2").body())["sessions"].size(), 1u);
  EXPECT_EQ(get("/api/v1/sessions?limit=1000").result(), http::status::bad_request);
  EXPECT_EQ(get("/api/v1/sessions", http::verb::put).result(), http::status::method_not_allowed);
  EXPECT_EQ(get("/api/v1/sessions/0").result(), http::status::not_found);
  EXPECT_EQ(get("/api/v1/sessions/x1").result(), http::status::not_found);
}

TEST_F(RouterTest, TheWatchIsAWebSocketEndpoint) {
  // A plain GET: 426 and the header that says how to ask; without a hub: 503.
  WatchHub hub("{}");
  Request plain{http::verb::get, "/api/v1/watch", 11};
  Response r = route(plain, ctx(&hub), kLocal);
  EXPECT_EQ(r.result(), http::status::upgrade_required);
  EXPECT_EQ(r[http::field::upgrade], "websocket");
  EXPECT_EQ(get("/api/v1/watch").result(), http::status::service_unavailable);
  EXPECT_FALSE(is_watch_upgrade(plain));
  // The upgrade request a WebSocket client sends (RFC 6455 section 4.1).
  Request upgrade{http::verb::get, "/api/v1/watch?x=1", 11};
  upgrade.set(http::field::connection, "Upgrade");
  upgrade.set(http::field::upgrade, "websocket");
  upgrade.set(http::field::sec_websocket_key, "dGhlIHNhbXBsZSBub25jZQ==");
  upgrade.set(http::field::sec_websocket_version, "13");
  EXPECT_TRUE(is_watch_upgrade(upgrade));
  Request elsewhere = upgrade;
  elsewhere.target("/api/v1/health");
  EXPECT_FALSE(is_watch_upgrade(elsewhere));
}

TEST_F(RouterTest, StaticFilesHaveTheirContentTypes) {
  Response r = get("/");
  EXPECT_EQ(r.result(), http::status::ok);
  EXPECT_EQ(r.body(), "<h1>home</h1>");
  EXPECT_EQ(r[http::field::content_type], "text/html; charset=utf-8");
  r = get("/app.js?v=3");
  EXPECT_EQ(r.result(), http::status::ok);
  EXPECT_EQ(r[http::field::content_type], "text/javascript; charset=utf-8");
  EXPECT_EQ(get("/sub/").body(), "sub");
  EXPECT_EQ(get("/sub").body(), "sub");
}

TEST_F(RouterTest, HeadHasLengthButNoBody) {
  const Response r = get("/app.js", http::verb::head);
  EXPECT_EQ(r.result(), http::status::ok);
  EXPECT_TRUE(r.body().empty());
  EXPECT_EQ(r[http::field::content_length], "10");
}

TEST_F(RouterTest, TraversalAttemptsAreRefused) {
  for (const std::string t : {"/../secret.txt", "/sub/../../secret.txt", "/%2e%2e/secret.txt", "/%2E%2E%2Fsecret.txt",
                              "/sub/%2e%2e/%2e%2e/secret.txt", "//etc/passwd", "/..%5csecret.txt",
                              "/./index.html"}) {
    const Response r = get(t);
    EXPECT_EQ(r.result(), http::status::forbidden) << t;
    EXPECT_EQ(r.body().find("SECRET"), std::string::npos) << t;
  }
  for (const std::string t : {"/leak.txt", "/etc/passwd", "/etc/hostname"}) {
    const Response r = get(t);
    EXPECT_EQ(r.result(), http::status::forbidden) << t << " (symlink out of the root)";
  }
  // Absolute-form and non-slash targets are not origin-form: a bad request.
  EXPECT_EQ(get("http://localhost/etc/passwd").result(), http::status::bad_request);
  EXPECT_EQ(get("etc/passwd").result(), http::status::bad_request);
  EXPECT_EQ(get("/%zz").result(), http::status::bad_request);
  EXPECT_EQ(get("/a%00b").result(), http::status::bad_request);
}

TEST_F(RouterTest, UnknownRoutesAreJson404) {
  for (const std::string t : {"/api/v1/nothing", "/nothing.html"}) {
    const Response r = get(t);
    EXPECT_EQ(r.result(), http::status::not_found) << t;
    EXPECT_EQ(r[http::field::content_type], "application/json");
    EXPECT_EQ(nlohmann::json::parse(r.body())["error"]["status"], 404);
  }
}

TEST_F(RouterTest, WrongMethodIs405WithAllow) {
  const Response r = get("/api/v1/health", http::verb::post);
  EXPECT_EQ(r.result(), http::status::method_not_allowed);
  EXPECT_EQ(r[http::field::allow], "GET, HEAD");
}

// Access (api/access.h) through the router: every route that needs the token answers 401
// with "WWW-Authenticate: Bearer" (RFC 6750 section 3) before its own checks, the open
// ones answer as before.
TEST_F(RouterTest, RoutesThatNeedTheTokenAre401WithTheChallenge) {
  const auto ask = [&](http::verb verb, const std::string& target, const std::string& authorization, Caller caller) {
    Request req{verb, target, 11};
    if (!authorization.empty()) req.set(http::field::authorization, authorization);
    req.body() = R"({"athlete":{"name":"Ann","age_years":30}})";
    req.prepare_payload();
    return route(req, ctx(), caller);
  };
  const Caller remote{false};
  for (const auto& [verb, target] : std::vector<std::pair<http::verb, std::string>>{
           {http::verb::post, "/api/v1/sessions"},
           {http::verb::post, "/api/v1/sessions/1/stop"},
           {http::verb::get, "/api/v1/sessions/1"},
           {http::verb::get, "/api/v1/nothing"},  // unknown /api/ routes too: a later export is protected
           {http::verb::delete_, "/api/v1/sessions/1"}}) {
    SCOPED_TRACE(target);
    for (Caller c : {kLocal, remote}) {
      Response r = ask(verb, target, "", c);
      EXPECT_EQ(r.result(), http::status::unauthorized);
      EXPECT_EQ(r[http::field::www_authenticate], "Bearer realm=\"physiod\"");
      EXPECT_EQ(nlohmann::json::parse(r.body())["error"]["reason"], "Unauthorized");
      r = ask(verb, target, "Bearer wrong-token-0123456789", c);
      EXPECT_EQ(r.result(), http::status::unauthorized);
      EXPECT_EQ(r[http::field::www_authenticate], "Bearer realm=\"physiod\", error=\"invalid_token\"");
      EXPECT_EQ(r.body().find(access_.token), std::string::npos);
      EXPECT_NE(ask(verb, target, "Bearer " + access_.token, c).result(), http::status::unauthorized);
    }
  }
  // Health: open from loopback, the token from elsewhere, or open_read.
  EXPECT_EQ(ask(http::verb::get, "/api/v1/health", "", kLocal).result(), http::status::ok);
  EXPECT_EQ(ask(http::verb::get, "/api/v1/health", "", remote).result(), http::status::unauthorized);
  EXPECT_EQ(ask(http::verb::get, "/api/v1/health?token=" + access_.token, "", remote).result(), http::status::ok);
  access_.open_read = true;
  EXPECT_EQ(ask(http::verb::get, "/api/v1/health", "", remote).result(), http::status::ok);
  // The dashboard's files are open to all: the page must load to read its token.
  EXPECT_EQ(ask(http::verb::get, "/", "", remote).result(), http::status::ok);
  // A route without a policy refuses every token.
  Request req{http::verb::get, "/api/v1/sessions/1", 11};
  req.set(http::field::authorization, "Bearer " + access_.token);
  EXPECT_EQ(route(req, RouteContext{backend_, files_}, kLocal).result(), http::status::unauthorized);
}

// Issue 13: a target that is not printable ASCII, or that decodes to bytes that are not
// UTF-8, is a bad request with a JSON body that is valid UTF-8; it never reaches a
// serialiser as raw bytes.
TEST_F(RouterTest, TargetsThatAreNotAsciiAreBadRequestsWithValidJson) {
  for (const std::string& t : {std::string("/api/v1/nothing\xff"), std::string("/index.html\x80"),
                              std::string("/\xc3\xa9"), std::string("/a b"), std::string("/a\tb"),
                              std::string("/api/v1/%ff"), std::string("/%c0%af"), std::string("/x%ed%a0%80")}) {
    const Response r = get(t);
    EXPECT_EQ(r.result(), http::status::bad_request) << t;
    EXPECT_FALSE(r.keep_alive()) << t;
    const auto j = nlohmann::json::parse(r.body());  // throws on invalid UTF-8
    EXPECT_EQ(j["error"]["status"], 400);
    EXPECT_NE(j["error"]["message"].get<std::string>().find("percent-encoded"), std::string::npos) << t;
  }
  // Percent-encoded UTF-8 is a fine target: a file named with it is simply not there.
  const Response r = get("/caf%C3%A9.html");
  EXPECT_EQ(r.result(), http::status::not_found);
  EXPECT_NE(nlohmann::json::parse(r.body())["error"]["message"].get<std::string>().find("caf\xC3\xA9"),
            std::string::npos);
}

TEST_F(RouterTest, HeadOfAnErrorHasNoBody) {
  for (const std::string& t : {std::string("/api/v1/nothing"), std::string("\xcb"), std::string("/%zz")}) {
    const Response r = get(t, http::verb::head);
    EXPECT_GE(r.result_int(), 400u) << t;
    EXPECT_TRUE(r.body().empty()) << t << " (RFC 9110 section 9.3.2)";
  }
}

// Outside text in a JSON response (a device's message, a path) that is not UTF-8 is
// written with U+FFFD in its place: the one serialiser never throws on it.
TEST(JsonResponse, InvalidUtf8InAStringBecomesTheReplacementCharacter) {
  const Response r = json_response(http::status::ok, nlohmann::json{{"detail", "EIO on /dev/ttyUSB0\xff\xfe"}});
  const auto j = nlohmann::json::parse(r.body());
  EXPECT_EQ(j["detail"], "EIO on /dev/ttyUSB0\xEF\xBF\xBD\xEF\xBF\xBD");
  const Response e = error_response(http::status::not_found, "no such endpoint: /x\xff");
  EXPECT_EQ(nlohmann::json::parse(e.body())["error"]["message"], "no such endpoint: /x\xEF\xBF\xBD");
}

TEST(StaticFilesMissingRoot, EverythingIsNotFound) {
  const StaticFiles f("/nonexistent-physiod-root");
  EXPECT_EQ(f.lookup("/index.html").status, FileLookup::not_found);
}

TEST(ContentType, KnownAndUnknownExtensions) {
  EXPECT_EQ(content_type_for("a.css"), "text/css; charset=utf-8");
  EXPECT_EQ(content_type_for("a.svg"), "image/svg+xml");
  EXPECT_EQ(content_type_for("a.bin"), "application/octet-stream");
}

}  // namespace
}  // namespace physiod::api
