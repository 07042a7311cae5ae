// Routing as a pure function: health, the watch endpoint, static files, traversal
// refusals, 404, 405.
#include "api/router.h"

#include "api/watch_hub.h"

#include <gtest/gtest.h>

#include "tests/support/temp_dir.h"

namespace physiod::api {
namespace {

namespace fs = std::filesystem;
using physiod::test::TempDir;
using physiod::test::write_file;

class FixedBackend final : public Backend {
 public:
  HealthReport health() const override {
    HealthReport h;
    h.version = "9.9.9";
    h.uptime_s = 12.5;
    h.database = {"/tmp/x.db", "open", 1, "wal", true, "ok"};
    h.devices = {{"imu", "simulated", "streaming", ""}, {"gas", "hardware", "reconnecting", "EIO"}};
    return h;
  }
};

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
  Response get(const std::string& target, http::verb verb = http::verb::get) {
    Request req{verb, target, 11};
    return route(req, RouteContext{backend_, files_});
  }
  TempDir dir_;
  FixedBackend backend_;
  StaticFiles files_{dir_ / "web"};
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

TEST_F(RouterTest, TheWatchIsAWebSocketEndpoint) {
  // A plain GET: 426 and the header that says how to ask; without a hub: 503.
  WatchHub hub("{}");
  Request plain{http::verb::get, "/api/v1/watch", 11};
  Response r = route(plain, RouteContext{backend_, files_, &hub});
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
