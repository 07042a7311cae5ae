// The real physiod binary: start on an ephemeral port with a temporary database,
// probe health, files, traversal, 404, 400 and 413, watch the systemd notify
// messages, stop with SIGTERM, and check the database it left behind.
#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "db/appender.h"
#include "db/schema.h"
#include "db/session_store.h"
#include "tests/db/store_test_data.h"
#include "tests/support/process.h"
#include "tests/support/raw_http.h"
#include "tests/support/sqlite_rows.h"
#include "tests/support/temp_dir.h"

namespace physiod::test {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

// A datagram socket standing in for systemd's notify socket.
class NotifySocket {
 public:
  explicit NotifySocket(const fs::path& path) : path_(path) {
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_NONBLOCK, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::snprintf(a.sun_path, sizeof a.sun_path, "%s", path.c_str());
    EXPECT_EQ(::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  }
  ~NotifySocket() { ::close(fd_); }
  std::string drain() {
    std::string all;
    char buf[1024];
    ssize_t n;
    while ((n = ::recv(fd_, buf, sizeof buf, 0)) > 0) all.append(buf, static_cast<std::size_t>(n)).push_back('|');
    return all;
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
  int fd_ = -1;
};

int port_from(const std::string& line) {
  const std::string prefix = "http://127.0.0.1:";
  const auto at = line.find(prefix);
  return at == std::string::npos ? -1 : std::atoi(line.c_str() + at + prefix.size());
}

TEST(Physiod, ServesStopsCleanlyAndLeavesAMigratedDatabase) {
  TempDir dir;
  fs::create_directories(dir / "web");
  write_file(dir / "web" / "index.html", "<!doctype html><title>t</title>");
  write_file(dir / "web" / "style.css", "body{}");
  write_file(dir / "outside.txt", "OUTSIDE");
  fs::create_symlink(dir / "outside.txt", dir / "web" / "link.txt");
  fs::create_directory_symlink("/etc", dir / "web" / "etc");
  write_file(dir / "physiod.json",
             nlohmann::json{{"web_root", (dir / "web").string()}, {"http", {{"body_limit_bytes", 1000}}}}.dump());
  NotifySocket notify(dir / "notify.sock");
  const fs::path db = dir / "state" / "s.db";

  Process p({PHYSIOD_BIN, "--config", (dir / "physiod.json").string(), "--db", db.string(), "--listen",
             "127.0.0.1:0", "--simulate"},
            {{"NOTIFY_SOCKET", notify.path().string()}, {"WATCHDOG_USEC", "200000"}});
  const auto line = p.wait_for_line("dashboard at", 20s);
  ASSERT_TRUE(line) << p.output();
  const int port = port_from(*line);
  ASSERT_GT(port, 0) << *line;
  EXPECT_NE(line->find("<6>"), std::string::npos) << "info lines carry the syslog priority";

  // Health. The start-up quick_check runs while serving: "checking" first, then "ok".
  RawReply r = raw_get(port, "/api/v1/health");
  ASSERT_EQ(r.status, 200) << r.headers;
  nlohmann::json health = nlohmann::json::parse(r.body);
  for (int i = 0; i < 100 && health["database"]["integrity"] == "checking"; ++i) {
    std::this_thread::sleep_for(50ms);
    health = nlohmann::json::parse(raw_get(port, "/api/v1/health").body);
  }
  EXPECT_EQ(health["database"]["state"], "open");
  EXPECT_EQ(health["database"]["integrity"], "ok");
  EXPECT_EQ(health["database"]["journal_mode"], "wal");
  EXPECT_EQ(health["devices"].size(), 2u);
  EXPECT_EQ(health["devices"][0]["source"], "simulated");
  EXPECT_TRUE(health["version"].is_string());

  // A static file with its content type.
  r = raw_get(port, "/style.css");
  EXPECT_EQ(r.status, 200);
  EXPECT_NE(r.headers.find("Content-Type: text/css"), std::string::npos) << r.headers;
  EXPECT_EQ(r.body, "body{}");

  // Traversal: dot-dot, encoded dot-dot, absolute, symlinks out of the root.
  for (const std::string t : {"/../outside.txt", "/%2e%2e/outside.txt", "/%2E%2E%2foutside.txt", "//etc/passwd",
                              "/link.txt", "/etc/passwd", "http://127.0.0.1/etc/passwd", "/..%2f..%2f..%2fetc%2fpasswd"}) {
    r = raw_get(port, t);
    EXPECT_TRUE(r.status == 403 || r.status == 400) << t << " -> " << r.status;
    EXPECT_EQ(r.body.find("OUTSIDE"), std::string::npos) << t;
    EXPECT_EQ(r.body.find("root:"), std::string::npos) << t;
  }

  // 404 as JSON (an unknown /api/ route is 401 without the token: physiod_auth_test.cpp),
  // 400 for garbage, 413 for an oversized body.
  r = raw_get(port, "/nope.html");
  EXPECT_EQ(r.status, 404);
  EXPECT_EQ(nlohmann::json::parse(r.body)["error"]["status"], 404);
  r = raw_exchange(port, "this is not http\r\n\r\n");
  EXPECT_EQ(r.status, 400);
  r = raw_exchange(port, "GET / HTTP/1.1\r\nHost: x\r\nContent-Length: 5000\r\n\r\n" + std::string(5000, 'a'));
  EXPECT_EQ(r.status, 413);

  // systemd notify: READY=1 after start, watchdog pings from the main loop.
  std::this_thread::sleep_for(500ms);
  std::string notes = notify.drain();
  EXPECT_NE(notes.find("READY=1"), std::string::npos) << notes;
  EXPECT_NE(notes.find("WATCHDOG=1"), std::string::npos) << notes;

  // SIGTERM: exit 0 within 2 s.
  const auto t0 = std::chrono::steady_clock::now();
  p.signal(SIGTERM);
  const auto code = p.wait(2s);
  ASSERT_TRUE(code) << "physiod did not stop within 2 s";
  EXPECT_EQ(*code, 0) << p.output();
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 2s);
  EXPECT_NE(notify.drain().find("STOPPING=1"), std::string::npos);
  EXPECT_NE(p.output().find("database closed"), std::string::npos);

  // The database is closed (a clean close checkpoints and removes the WAL) and has the schema.
  EXPECT_FALSE(fs::exists(db.string() + "-wal")) << "the WAL is checkpointed and removed on close";
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open_v2(db.c_str(), &raw, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  sqlite3_stmt* st = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(raw, "SELECT max(version) FROM schema_version", -1, &st, nullptr), SQLITE_OK);
  ASSERT_EQ(sqlite3_step(st), SQLITE_ROW);
  EXPECT_GE(sqlite3_column_int(st, 0), 1);
  sqlite3_finalize(st);
  sqlite3_close(raw);
}

TEST(Physiod, BadConfigurationExitsWithCode2AndNamesTheKey) {
  TempDir dir;
  struct Case {
    std::string json, message;
  } cases[] = {
      {R"({"gas": {"baud": "fast"}})", "key 'gas.baud': expected an integer"},
      {R"({"colour": "blue"})", "unknown key 'colour'"},
      {R"({"imu": {"i2c_address": 300}})", "key 'imu.i2c_address': 300 is out of range"},
      {R"({"listen": "nowhere"})", "key 'listen'"},
      {R"({"listen": )", "not valid JSON"},
  };
  for (const Case& c : cases) {
    write_file(dir / "bad.json", c.json);
    const RunResult r = run({PHYSIOD_BIN, "--config", (dir / "bad.json").string(), "--db", (dir / "x.db").string()});
    EXPECT_EQ(r.exit_code, 2) << c.json << "\n" << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err;
    EXPECT_EQ(r.err.rfind("<3>", 0), 0u) << "errors carry the syslog error priority: " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
  }
  EXPECT_EQ(run({PHYSIOD_BIN, "--config", (dir / "missing.json").string()}).exit_code, 2);
  EXPECT_EQ(run({PHYSIOD_BIN, "--bogus"}).exit_code, 2);
  // The simulation's options need the simulated devices: hardware runs at real time.
  for (const std::vector<std::string>& args : {std::vector<std::string>{"--speed", "20"},
                                               {"--simulate-truth", (dir / "t.ndjson").string()},
                                               {"--simulate-bus-drop", "10:1"},
                                               {"--simulate-imu-errors", (dir / "e.json").string()}}) {
    std::vector<std::string> argv{PHYSIOD_BIN, "--db", (dir / "x.db").string()};
    argv.insert(argv.end(), args.begin(), args.end());
    const RunResult r = run(argv);
    EXPECT_EQ(r.exit_code, 2) << args[0];
    EXPECT_NE(r.err.find(args[0] + " needs the simulated devices (--simulate)"), std::string::npos) << r.err;
  }
}

// A state folder physiod cannot write, or cannot create, is one error line naming the
// folder, its owner and mode, the user physiod runs as and the command that fixes it;
// a missing one it can create is created. Run as an unprivileged user (root writes
// anywhere): the test needs root to switch to nobody, as CI has.
TEST(Physiod, AStateFolderItCannotWriteIsNamedWithTheFix) {
  if (geteuid() != 0) GTEST_SKIP() << "needs root, to run physiod as nobody";
  TempDir dir;
  fs::permissions(dir.path(), fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                                  fs::perms::others_read | fs::perms::others_exec);
  // physiod where nobody may run it (the build tree may be in a folder only root enters).
  const fs::path physiod = dir / "physiod";
  fs::copy_file(PHYSIOD_BIN, physiod);
  const auto as_nobody = [&](const fs::path& db) {
    return run({"/usr/bin/setpriv", "--reuid=65534", "--regid=65534", "--clear-groups", physiod.string(), "--simulate",
                "--db", db.string(), "--listen", "127.0.0.1:0"});
  };
  const std::string user = [] {
    const RunResult r = run({"/usr/bin/getent", "passwd", "65534"});
    return r.out.substr(0, r.out.find(':'));
  }();
  ASSERT_FALSE(user.empty());

  fs::create_directory(dir / "root-owned");  // 0755 root:root, as the umask gives
  fs::permissions(dir / "root-owned", fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                                          fs::perms::others_read | fs::perms::others_exec);
  RunResult r = as_nobody(dir / "root-owned" / "s.db");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("the state folder " + (dir / "root-owned").string() + " is not writable by the user physiod runs as (" +
                       user + "): Permission denied (" + (dir / "root-owned").string() + " is root:root drwxr-xr-x); run 'chown " +
                       user + " " + (dir / "root-owned").string() + "'"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
  EXPECT_TRUE(fs::is_empty(dir / "root-owned"));

  r = as_nobody(dir / "root-owned" / "missing" / "s.db");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("cannot create the state folder " + (dir / "root-owned" / "missing").string() +
                       ": Permission denied (" + (dir / "root-owned").string() + " is root:root drwxr-xr-x; physiod runs as " +
                       user + "); create it for that user ('install -d -o " + user + " -m 0700 "),
            std::string::npos)
      << r.err;

  // A missing folder it may create: created, and physiod serves from it.
  fs::create_directory(dir / "open");
  fs::permissions(dir / "open", fs::perms::all);
  Process p({"/usr/bin/setpriv", "--reuid=65534", "--regid=65534", "--clear-groups", physiod.string(), "--simulate",
             "--db", (dir / "open" / "state" / "s.db").string(), "--listen", "127.0.0.1:0"});
  ASSERT_TRUE(p.wait_for_line("dashboard at", 20s)) << p.output();
  EXPECT_TRUE(fs::exists(dir / "open" / "state" / "s.db"));
  p.signal(SIGTERM);
  EXPECT_EQ(p.wait(5s), 0) << p.output();
}

TEST(Physiod, RefusesANewerDatabaseWithoutTouchingIt) {
  TempDir dir;
  const fs::path db = dir / "future.db";
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open(db.c_str(), &raw), SQLITE_OK);
  sqlite3_exec(raw, "CREATE TABLE schema_version (version INTEGER); INSERT INTO schema_version VALUES (77);", nullptr,
               nullptr, nullptr);
  sqlite3_close(raw);
  const std::string before = read_file(db);
  const RunResult r = run({PHYSIOD_BIN, "--db", db.string(), "--listen", "127.0.0.1:0"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("schema version 77, newer than this physiod knows"), std::string::npos) << r.err;
  EXPECT_EQ(read_file(db), before);
}

// store.imu_retention_days: at start-up the raw IMU of a session started longer ago is
// deleted, its breaths kept; a recent session's raw IMU is kept.
TEST(Physiod, RetentionDeletesOldRawImuAtStartUp) {
  TempDir dir;
  const fs::path db = dir / "s.db";
  {
    db::Database d = db::Database::open(db);
    for (const char* started : {"2020-01-01T08:00:00Z", "2099-01-01T08:00:00Z"}) {
      db::NewSession s;
      s.started_utc = started;
      SimulatedSession data;
      data.session_id = db::create_session(d, s);
      db::Appender app(d);
      d.exec("BEGIN");
      for (int second = 0; second < 3; ++second) {
        app.append(data.imu_chunk(second));
        db::StoredBreath b;
        b.session_id = data.session_id;
        b.seq = ++data.seq;
        b.t_s = second + 0.5;
        b.vo2_ml_min = 1000.0;
        app.append(b);
      }
      d.exec("COMMIT");
      db::set_session_state(d, data.session_id, db::SessionState::stopped, std::string(started));
    }
  }
  write_file(dir / "physiod.json", R"({"store": {"imu_retention_days": 30}})");
  Process p({PHYSIOD_BIN, "--config", (dir / "physiod.json").string(), "--db", db.string(), "--listen", "127.0.0.1:0",
             "--simulate"});
  const auto line = p.wait_for_line("dashboard at", 20s);
  ASSERT_TRUE(line) << p.output();
  EXPECT_NE(p.output().find("retention: 3 raw IMU chunk(s) of sessions started more than 30 days ago deleted"),
            std::string::npos)
      << p.output();
  EXPECT_EQ(query(db, "SELECT COUNT(*) FROM imu_chunks WHERE session_id = 1"), (std::vector<std::string>{"0"}));
  EXPECT_EQ(query(db, "SELECT COUNT(*) FROM imu_chunks WHERE session_id = 2"), (std::vector<std::string>{"3"}));
  EXPECT_EQ(query(db, "SELECT COUNT(*) FROM breaths"), (std::vector<std::string>{"6"}));
}

// SIGHUP re-reads the configuration file: the log level and the retention apply at once,
// a changed device key is named as needing a restart, and a file that does not load
// changes nothing (the daemon serves on).
TEST(Physiod, SighupAppliesWhatItCanAndNamesWhatNeedsARestart) {
  TempDir dir;
  const fs::path config = dir / "physiod.json";
  write_file(config, R"({"log_level": "info"})");
  Process p({PHYSIOD_BIN, "--config", config.string(), "--db", (dir / "s.db").string(), "--listen", "127.0.0.1:0",
             "--simulate"});
  ASSERT_TRUE(p.wait_for_line("dashboard at", 20s)) << p.output();
  write_file(config, R"({"log_level": "debug", "gas": {"baud": 9600}, "store": {"imu_retention_days": 7}})");
  p.signal(SIGHUP);
  const auto line = p.wait_for_line("SIGHUP:", 10s);
  ASSERT_TRUE(line) << p.output();
  EXPECT_NE(line->find("applied log_level, store.imu_retention_days; needs a restart: gas.baud"), std::string::npos)
      << *line;
  EXPECT_NE(p.output().find("retention: 0 raw IMU chunk(s) of sessions started more than 7 days ago deleted"),
            std::string::npos)
      << p.output();
  write_file(config, "{ not JSON");
  p.signal(SIGHUP);
  const auto refused = p.wait_for_line("the running configuration stays", 10s);
  ASSERT_TRUE(refused) << p.output();
  EXPECT_NE(refused->find("<3>"), std::string::npos);
  EXPECT_FALSE(p.wait(300ms)) << p.output();  // still serving
}

// Under physiod.socket systemd binds the ports (80 and 443) and passes them
// (sd_listen_fds(3)); systemd-socket-activate(1) does the same here: physiod serves on
// both passed sockets and does not bind its 'listen' address (port 1 here, which it could
// not bind anyway).
TEST(Physiod, ServesOnTheSocketsSystemdPasses) {
  TempDir dir;
  // Two free ports: bound by the kernel's choice (both at once, so they differ), then
  // released for systemd-socket-activate.
  std::vector<std::string> addresses;
  int probes[2];
  for (int& probe : probes) {
    probe = socket(AF_INET, SOCK_STREAM, 0);
    ASSERT_GE(probe, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t len = sizeof a;
    ASSERT_EQ(bind(probe, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
    ASSERT_EQ(getsockname(probe, reinterpret_cast<sockaddr*>(&a), &len), 0);
    addresses.push_back("127.0.0.1:" + std::to_string(ntohs(a.sin_port)));
  }
  for (const int probe : probes) close(probe);
  Process p({"/usr/bin/env", "systemd-socket-activate", "--listen", addresses[0], "--listen", addresses[1], PHYSIOD_BIN,
             "--db", (dir / "a.db").string(), "--listen", "127.0.0.1:1", "--simulate"});
  ASSERT_TRUE(p.wait_for_line("Listening on", 10s)) << "systemd-socket-activate (package systemd): " << p.output();
  // The first connection starts physiod (Accept=no); the kernel queues it meanwhile.
  for (const std::string& address : addresses) {
    RunResult r = run({PHYSIO_BIN, "health", "--url", "http://" + address});
    EXPECT_EQ(r.exit_code, 0) << r.err << p.output();
    EXPECT_EQ(nlohmann::json::parse(r.out)["status"], "ok") << r.out;
  }
  EXPECT_TRUE(p.wait_for_line("serving on the 2 sockets systemd passed", 5s)) << p.output();
  const auto announced = p.wait_for_line("dashboard at", 5s);
  ASSERT_TRUE(announced) << p.output();
  EXPECT_NE(announced->find("dashboard at http://" + addresses[0] + "/"), std::string::npos) << *announced;
  p.signal(SIGTERM);
  EXPECT_EQ(p.wait(5s), 0) << p.output();
}

TEST(Physiod, VersionAndHelp) {
  RunResult r = run({PHYSIOD_BIN, "--version"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_EQ(r.out.rfind("physiod ", 0), 0u);
  r = run({PHYSIOD_BIN, "--help"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("--simulate"), std::string::npos);
  EXPECT_NE(r.out.find("gas.baud = 115200"), std::string::npos);
}

TEST(Physio, HealthQueriesARunningDaemon) {
  TempDir dir;
  Process p({PHYSIOD_BIN, "--db", (dir / "a.db").string(), "--listen", "127.0.0.1:0", "--simulate"});
  const auto line = p.wait_for_line("dashboard at", 20s);
  ASSERT_TRUE(line) << p.output();
  const int port = port_from(*line);
  RunResult r = run({PHYSIO_BIN, "health", "--url", "http://127.0.0.1:" + std::to_string(port)});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["database"]["schema_version"], physiod::db::latest_schema_version());
  p.signal(SIGTERM);
  EXPECT_EQ(p.wait(2s), 0);
  r = run({PHYSIO_BIN, "health", "--url", "http://127.0.0.1:" + std::to_string(port)});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("cannot connect"), std::string::npos) << r.err;
}

TEST(Physio, DispatchHelpVersionAndUnknownCommands) {
  RunResult r = run({PHYSIO_BIN, "help"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("health"), std::string::npos);
  r = run({PHYSIO_BIN, "help", "health"});
  EXPECT_NE(r.out.find("--url"), std::string::npos);
  EXPECT_EQ(run({PHYSIO_BIN, "--version"}).exit_code, 0);
  r = run({PHYSIO_BIN, "frobnicate"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("unknown command 'frobnicate'"), std::string::npos);
  EXPECT_EQ(run({PHYSIO_BIN}).exit_code, 2);
}

}  // namespace
}  // namespace physiod::test
