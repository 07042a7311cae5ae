// The API token on the real physiod (api/access.h, daemon/api_token.h): the auth matrix
// of every write and export route (no token 401, wrong token 401, the token its own
// status), the query form on the watch and a download, the watch and health open from
// loopback only, a token file others may read refused with the fix, SIGHUP with a new
// token, the refused-request log's rate limit, and physio's token, session and health
// commands with the token (the QR code decoded by zbarimg).
#include <gtest/gtest.h>
#include <signal.h>

#include <fstream>
#include <regex>
#include <thread>

#include <nlohmann/json.hpp>

#include "tests/support/daemon.h"
#include "tests/support/process.h"
#include "tests/support/raw_http.h"
#include "tests/support/temp_dir.h"
#include "tests/support/watch_client.h"

namespace physiod::test {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

constexpr const char* kWrongToken = "wrong-token-0123456789abcdef";
const std::string kAthlete = R"({"athlete":{"name":"Ann","age_years":30}})";

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::string file_token(const fs::path& dir) {
  std::string t = read_text(dir / "token");
  return t.substr(0, t.find('\n'));
}

std::string request(const std::string& method, const std::string& target, const std::string& authorization,
                    const std::string& body = {}) {
  return request_bytes(method, target, authorization, body);
}

std::string watch_upgrade(const std::string& target) {
  return "GET " + target +
         " HTTP/1.1\r\nHost: gateway\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
         "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n";
}

std::size_t count_of(const std::string& text, const std::string& needle) {
  std::size_t n = 0;
  for (auto at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1)) ++n;
  return n;
}

// A simulated physiod on loopback or on every address, with its database (and so its
// token) in `dir`.
struct Daemon {
  Daemon(const fs::path& dir, const std::string& listen, std::vector<std::string> extra = {})
      : process([&] {
          std::vector<std::string> argv{PHYSIOD_BIN, "--db", (dir / "s.db").string(), "--listen", listen, "--simulate"};
          argv.insert(argv.end(), extra.begin(), extra.end());
          return argv;
        }()) {
    url = daemon_url(process);
    port = url.empty() ? -1 : port_of(url);
  }
  Process process;
  std::string url;
  int port = -1;
};

TEST(PhysiodAuth, EveryWriteAndExportRouteIs401WithoutOrWithAWrongTokenAndServedWithIt) {
  TempDir dir;
  Daemon d(dir.path(), "127.0.0.1:0");
  ASSERT_GT(d.port, 0) << d.process.output();
  const std::string token = file_token(dir.path());
  ASSERT_EQ(token.size(), 64u) << "made at the first start, next to the database";
  const std::string right = "Bearer " + token, wrong = std::string("Bearer ") + kWrongToken;

  struct Route {
    std::string method, target, body;
    int served;  // the route's own status with the token (the three run in this order)
  };
  // The calibration routes first: between sessions. Athlete 1 is the session's (made with
  // its start), athlete 2 is made here.
  for (const Route& r : std::vector<Route>{
                                           {"GET", "/api/v1/sessions/1/models/vo2?kernel=tc", "", 404},  // no session yet
                                           {"POST", "/api/v1/calibrations", R"({"field_uT":50,"inclination_deg":60})", 201},
                                           {"GET", "/api/v1/calibrations/procedure", "", 200},
                                           {"POST", "/api/v1/calibrations/procedure/skip", "", 200},
                                           {"POST", "/api/v1/calibrations/procedure/retry", R"({"pose":1})", 200},
                                           {"POST", "/api/v1/calibrations/procedure/cancel", "", 200},
                                           {"POST", "/api/v1/calibrations/procedure/finish", "", 409},  // none runs
                                           {"POST", "/api/v1/calibrations/import", R"({"sensor":"accel"})", 422},
                                           {"GET", "/api/v1/calibrations", "", 200},
                                           {"GET", "/api/v1/calibrations/1", "", 404},
                                           {"POST", "/api/v1/calibrations/1/activate", "", 404},
                                           {"PUT", "/api/v1/simulation/imu", R"({"up":[0,0,1]})", 200},
                                           {"DELETE", "/api/v1/simulation/imu", "", 200},
                                           {"POST", "/api/v1/sessions", kAthlete, 201},
                                           {"GET", "/api/v1/sessions/1", "", 200},
                                           {"POST", "/api/v1/sessions/1/markers", R"({"text":"felt dizzy"})", 201},
                                           {"GET", "/api/v1/sessions/1/breaths.csv", "", 200},
                                           {"GET", "/api/v1/sessions/1/events", "", 200},
                                           {"GET", "/api/v1/sessions/1/session.csv", "", 409},  // running
                                           {"POST", "/api/v1/sessions/1/stop", "", 200},
                                           {"GET", "/api/v1/sessions/99", "", 404},
                                           {"DELETE", "/api/v1/sessions/99", "", 404},
                                           {"POST", "/api/v1/athletes", R"({"name":"Bea","birth_year":1990})", 201},
                                           {"GET", "/api/v1/athletes", "", 200},
                                           {"GET", "/api/v1/athletes/2", "", 200},
                                           {"PUT", "/api/v1/athletes/2", R"({"name":"Bea","mass_kg":61})", 200},
                                           {"GET", "/api/v1/athletes/1/export", "", 200},
                                           {"DELETE", "/api/v1/athletes/2", "", 204}}) {
    SCOPED_TRACE(r.method + " " + r.target);
    RawReply a = raw_exchange(d.port, request(r.method, r.target, "", r.body));
    EXPECT_EQ(a.status, 401) << a.body;
    EXPECT_NE(a.headers.find("WWW-Authenticate: Bearer realm=\"physiod\""), std::string::npos) << a.headers;
    EXPECT_EQ(nlohmann::json::parse(a.body)["error"]["status"], 401);
    a = raw_exchange(d.port, request(r.method, r.target, wrong, r.body));
    EXPECT_EQ(a.status, 401) << a.body;
    EXPECT_NE(a.headers.find("error=\"invalid_token\""), std::string::npos) << a.headers;
    a = raw_exchange(d.port, request(r.method, r.target, right, r.body));
    EXPECT_EQ(a.status, r.served) << a.body;
  }
  // A download link: the export's URL with ?token=; a write's URL may not carry it.
  EXPECT_EQ(raw_get(d.port, "/api/v1/sessions/1?token=" + token).status, 200);
  EXPECT_EQ(raw_get(d.port, std::string("/api/v1/sessions/1?token=") + kWrongToken).status, 401);
  EXPECT_EQ(raw_exchange(d.port, request("POST", "/api/v1/sessions?token=" + token, "", kAthlete)).status, 401);
  // Health, the watch and the dashboard from loopback without a token.
  EXPECT_EQ(raw_get(d.port, "/api/v1/health").status, 200);
  EXPECT_EQ(raw_get(d.port, "/").status, 200);
  WatchClient watch(d.port);
  const auto frames = watch.read_for(500ms);
  ASSERT_FALSE(frames.empty());
  EXPECT_EQ(frames.front()["class"], "version");
  watch.close();
  // The token is never logged, not even from a query.
  d.process.signal(SIGTERM);
  EXPECT_EQ(d.process.wait(10s), 0);
  EXPECT_EQ(d.process.output().find(token), std::string::npos) << d.process.output();
  // The first refusal (the log says one a second): the first route of the matrix.
  EXPECT_NE(d.process.output().find("refused GET /api/v1/sessions/1/models/vo2"), std::string::npos)
      << d.process.output();
}

// From another address of this machine (not loopback): the watch and health need the
// token, in the header or (the browser's watch) as ?token=; api.open_read opens them.
TEST(PhysiodAuth, TheWatchAndHealthFromElsewhereNeedTheTokenUnlessOpenRead) {
  const std::string here = non_loopback_ipv4();
  ASSERT_FALSE(here.empty()) << "the test needs an IPv4 interface other than loopback on this machine";
  TempDir dir;
  Daemon d(dir.path(), "0.0.0.0:0");
  ASSERT_GT(d.port, 0) << d.process.output();
  const std::string token = file_token(dir.path());
  EXPECT_EQ(raw_exchange_at(here, d.port, request("GET", "/api/v1/health", "")).status, 401);
  EXPECT_EQ(raw_exchange_at(here, d.port, request("GET", "/api/v1/health", "Bearer " + token)).status, 200);
  EXPECT_EQ(raw_exchange_at(here, d.port, request("GET", "/api/v1/health?token=" + token, "")).status, 200);
  EXPECT_EQ(raw_exchange_at(here, d.port, request("GET", "/", "")).status, 200) << "the page loads to read its token";
  EXPECT_EQ(raw_exchange_at(here, d.port, watch_upgrade("/api/v1/watch"), 1000ms).status, 401);
  EXPECT_EQ(raw_exchange_at(here, d.port, watch_upgrade(std::string("/api/v1/watch?token=") + kWrongToken), 1000ms)
                .status,
            401);
  EXPECT_EQ(raw_exchange_at(here, d.port, watch_upgrade("/api/v1/watch?token=" + token), 1000ms).status, 101);
  EXPECT_EQ(d.process.output().find(token), std::string::npos) << "the watch's query is not logged";

  TempDir open_dir;
  const fs::path config = open_dir / "physiod.json";
  std::ofstream(config) << R"({"api": {"open_read": true}})";
  Daemon open(open_dir.path(), "0.0.0.0:0", {"--config", config.string()});
  ASSERT_GT(open.port, 0) << open.process.output();
  EXPECT_EQ(raw_exchange_at(here, open.port, request("GET", "/api/v1/health", "")).status, 200);
  EXPECT_EQ(raw_exchange_at(here, open.port, watch_upgrade("/api/v1/watch"), 1000ms).status, 101);
  EXPECT_EQ(raw_exchange_at(here, open.port, request("POST", "/api/v1/sessions", "", kAthlete)).status, 401)
      << "open_read opens reads only";
}

TEST(PhysiodAuth, ATokenFileOthersMayReadStopsPhysiodWithTheFix) {
  TempDir dir;
  const fs::path file = dir / "token";
  std::ofstream(file) << "0123456789abcdef0123456789abcdef\n";
  fs::permissions(file, fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read |
                            fs::perms::others_read);  // 0644
  Process p({PHYSIOD_BIN, "--db", (dir / "s.db").string(), "--listen", "127.0.0.1:0", "--simulate"});
  EXPECT_EQ(p.wait(10s), 1) << p.output();
  EXPECT_NE(p.output().find("<3>physiod: API token: the token file " + file.string() +
                            " has mode 0644: others may read it; run 'chmod 600 " + file.string() + "'"),
            std::string::npos)
      << p.output();
  EXPECT_EQ(p.output().find("0123456789abcdef"), std::string::npos) << "never the token";
  const RunResult r = run({PHYSIO_BIN, "token", "--db", (dir / "s.db").string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("chmod 600 " + file.string()), std::string::npos) << r.err;
}

TEST(PhysiodAuth, SighupWithANewTokenRefusesTheOldAndAcceptsTheNew) {
  TempDir dir;
  const fs::path config = dir / "physiod.json";
  const std::string a = "first-token-0123456789", b = "second-token-0123456789";
  std::ofstream(config) << nlohmann::json{{"api", {{"token", a}}}}.dump();
  fs::permissions(config, fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read |
                              fs::perms::others_read);  // 0644, as an editor leaves it
  Daemon d(dir.path(), "127.0.0.1:0", {"--config", config.string()});
  ASSERT_GT(d.port, 0) << d.process.output();
  EXPECT_FALSE(fs::exists(dir / "token")) << "the key names the token: no file made";
  EXPECT_NE(d.process.output().find("<4>physiod: " + config.string() + " names api.token and every user of this "
                                    "machine may read it: run 'chmod o-r " + config.string() + "'"),
            std::string::npos)
      << d.process.output();
  EXPECT_EQ(raw_exchange(d.port, request("POST", "/api/v1/sessions", "Bearer " + a, kAthlete)).status, 201);
  std::ofstream(config) << nlohmann::json{{"api", {{"token", b}}}}.dump();
  d.process.signal(SIGHUP);
  const auto line = d.process.wait_for_line("SIGHUP:", 10s);
  ASSERT_TRUE(line) << d.process.output();
  EXPECT_NE(line->find("applied api.token"), std::string::npos) << *line;
  EXPECT_EQ(raw_exchange(d.port, request("POST", "/api/v1/sessions/1/stop", "Bearer " + a)).status, 401);
  EXPECT_EQ(raw_exchange(d.port, request("POST", "/api/v1/sessions/1/stop", "Bearer " + b)).status, 200);
  // The key emptied: the token file, made now, applies; the configured one no longer.
  std::ofstream(config) << R"({"api": {"token": ""}})";
  d.process.signal(SIGHUP);
  const auto again = d.process.wait_for_line("SIGHUP:", 10s);
  ASSERT_TRUE(again) << d.process.output();
  EXPECT_NE(again->find("applied the token file " + (dir / "token").string()), std::string::npos) << *again;
  EXPECT_EQ(raw_get(d.port, "/api/v1/sessions/1?token=" + b).status, 401);
  EXPECT_EQ(raw_get(d.port, "/api/v1/sessions/1?token=" + file_token(dir.path())).status, 200);
  EXPECT_EQ(d.process.output().find(a), std::string::npos);
  EXPECT_EQ(d.process.output().find(b), std::string::npos);
}

TEST(PhysiodAuth, RefusedRequestsAreLoggedWithThePeerAtMostOncePerSecond) {
  TempDir dir;
  Daemon d(dir.path(), "127.0.0.1:0");
  ASSERT_GT(d.port, 0) << d.process.output();
  const auto started = std::chrono::steady_clock::now();
  EXPECT_EQ(raw_exchange(d.port, request("POST", "/api/v1/sessions", "", kAthlete)).status, 401);
  EXPECT_EQ(raw_exchange(d.port, request("POST", "/api/v1/sessions", std::string("Bearer ") + kWrongToken, kAthlete))
                .status,
            401);
  // Two refusals within a second: one line (a machine slower than that fails the premise).
  ASSERT_LT(std::chrono::steady_clock::now() - started, 1s);
  ASSERT_TRUE(d.process.wait_for_line("refused POST", 5s)) << d.process.output();
  std::this_thread::sleep_for(1100ms);
  EXPECT_EQ(count_of(d.process.output(), "refused POST"), 1u) << d.process.output();
  EXPECT_NE(d.process.output().find("<4>http: 127.0.0.1:"), std::string::npos) << "with the peer";
  // A second later the next is written, with the one held back counted.
  EXPECT_EQ(raw_get(d.port, "/api/v1/sessions/1").status, 401);
  const auto next = d.process.wait_for_line("refused GET", 5s);
  ASSERT_TRUE(next) << d.process.output();
  EXPECT_NE(next->find("(1 more refused since the last such line)"), std::string::npos) << *next;
}

TEST(PhysioToken, PrintsTheTokenAndTheDashboardUrlAndWritesItsQrCode) {
  TempDir dir;
  Daemon d(dir.path(), "127.0.0.1:0");
  ASSERT_GT(d.port, 0) << d.process.output();
  const std::string token = file_token(dir.path());
  const std::string db = (dir / "s.db").string();
  RunResult r = run({PHYSIO_BIN, "token", "--db", db, "--url", "http://gateway.local:8080/"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, token + "\nhttp://gateway.local:8080/?token=" + token + "\n");
  EXPECT_EQ(run({PHYSIO_BIN, "token", "--state-dir", dir.path().string()}).out,
            token + "\nhttp://127.0.0.1:8080/?token=" + token + "\n");
  const fs::path png = dir / "sticker.png";
  r = run({PHYSIO_BIN, "token", "--db", db, "--url", d.url, "--qr", png.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string url = d.url + "?token=" + token;
  EXPECT_EQ(r.out, token + "\n" + url + "\n");
  // The QR code decoded by another program (Debian's zbar-tools: scripts/deps installs it).
  const RunResult which = run({"/bin/sh", "-c", "command -v zbarimg"});
  ASSERT_EQ(which.exit_code, 0) << "zbarimg is missing: install zbar-tools (scripts/deps)";
  const std::string zbarimg = which.out.substr(0, which.out.find('\n'));
  const RunResult decoded = run({zbarimg, "--quiet", "--raw", png.string()});
  ASSERT_EQ(decoded.exit_code, 0) << decoded.err;
  EXPECT_EQ(decoded.out, url + "\n");
  // The configuration's token, when it names one; no file yet: the fix said.
  const fs::path config = dir / "physiod.json";
  std::ofstream(config) << R"({"api": {"token": "configured-token-0123456789"}})";
  EXPECT_EQ(run({PHYSIO_BIN, "token", "--config", config.string()}).out.substr(0, 28),
            "configured-token-0123456789\n");
  r = run({PHYSIO_BIN, "token", "--state-dir", (dir / "nothing").string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("physiod makes it at its first start"), std::string::npos) << r.err;
  EXPECT_EQ(run({PHYSIO_BIN, "token", "--token", "short"}).exit_code, 1);
  EXPECT_NE(run({PHYSIO_BIN, "help", "token"}).out.find("--qr FILE.png"), std::string::npos);
}

TEST(PhysioToken, SessionAndHealthSendTheToken) {
  TempDir dir;
  Daemon d(dir.path(), "127.0.0.1:0");
  ASSERT_GT(d.port, 0) << d.process.output();
  const std::string db = (dir / "s.db").string();
  RunResult r = run({PHYSIO_BIN, "session", "start", "--name", "Ann", "--age", "30", "--url", d.url, "--db", db});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(session_json(r)["id"], 1);
  r = run({PHYSIO_BIN, "session", "status", "1", "--url", d.url, "--state-dir", dir.path().string()});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  r = run({PHYSIO_BIN, "session", "stop", "1", "--url", d.url, "--token", kWrongToken});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("the daemon answered 401: wrong API token"), std::string::npos) << r.err;
  r = run({PHYSIO_BIN, "session", "stop", "1", "--url", d.url, "--state-dir", (dir / "nothing").string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("no API token"), std::string::npos) << r.err;
  r = run({PHYSIO_BIN, "session", "stop", "1", "--url", d.url, "--token", file_token(dir.path())});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(run({PHYSIO_BIN, "health", "--url", d.url, "--db", db}).exit_code, 0);
  EXPECT_EQ(run({PHYSIO_BIN, "health", "--url", d.url}).exit_code, 0) << "open from loopback";
}

}  // namespace
}  // namespace physiod::test
