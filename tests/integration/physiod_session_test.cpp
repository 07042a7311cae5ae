// Sessions on the real physiod --simulate, driven with the real `physio session` client
// (issue 14): a start with the stored accelerometer calibration in use, a refused second start, a stop without that session, breaths
// stored while it runs (the store's count and VO2 sum checked against the SQLite file
// itself), the raw IMU stored in one-second chunks, the stop stored behind the last rows, a repeated stop refused; then a session
// cut by kill -9 and restarted later than the resume window is found interrupted, with every breath committed
// before the kill still there and the file's integrity intact.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "model/text/utc_time.h"
#include "tests/support/daemon.h"
#include "tests/support/process.h"
#include "tests/support/sqlite_rows.h"
#include "tests/support/temp_dir.h"

namespace physiod::test {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

TEST(PhysiodSession, StartStopStoreAndInterruptedAfterKill) {
  TempDir dir;
  const fs::path db = dir.path() / "s.db";
  const std::vector<std::string> argv{PHYSIOD_BIN, "--simulate", "--db", db.string(), "--listen", "127.0.0.1:0"};
  auto daemon = std::make_unique<Process>(argv);
  std::string url = daemon_url(*daemon);
  ASSERT_FALSE(url.empty()) << daemon->output();
  url.pop_back();  // no trailing '/'

  // An accelerometer calibration in the samples' units (m/s^2) is stored and active, none of the
  // magnetometer: session 1 runs with the first, identity for the second, and says so.
  ASSERT_TRUE(execute(db, R"(INSERT INTO calibrations (created_utc, json) VALUES ('2026-12-17T08:00:00Z', )"
                          R"('{"sensor":"accel","method":"accel9","status":"ok","G":[[1.01,0,0],[0,0.99,0],[0,0,1.02]],)"
                          R"("o":[0.05,-0.1,0.2],"convention":"v_cal = G*v_raw + o","units":{"raw":"m/s^2",)"
                          R"("calibrated":"m/s^2"},"quality":{"accepted":true}}'))"));
  ASSERT_TRUE(execute(db, "INSERT INTO active_calibrations VALUES ('accel', 1, '2026-12-17T08:00:00Z')"));
  RunResult r = run({PHYSIO_BIN, "session", "start", "--name", "Ann", "--age", "30", "--mass-kg", "62", "--url", url, "--db", db.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json s = session_json(r);
  EXPECT_EQ(s["id"], 1);
  EXPECT_EQ(s["calibration"]["accel"]["id"], 1) << s.dump();
  // As systemd-timesyncd says (its flag file; none on this machine is "false").
  EXPECT_EQ(s["clock_synchronized"], fs::exists("/run/systemd/timesync/synchronized")) << s.dump();
  EXPECT_EQ(s["calibration"]["accel"]["calibration"]["o"], nlohmann::json::parse("[0.05,-0.1,0.2]"));
  EXPECT_TRUE(s["calibration"]["mag"].is_null());
  ASSERT_EQ(s["calibration"]["warnings"].size(), 1u) << s.dump();
  EXPECT_NE(s["calibration"]["warnings"][0].get<std::string>().find("no magnetometer calibration is active"),
            std::string::npos);
  EXPECT_EQ(s["state"], "running");
  EXPECT_EQ(s["athlete"]["hr_max_source"], "age");
  EXPECT_NEAR(s["athlete"]["hr_max_bpm"].get<double>(), 205.8 - 0.685 * 30.0, 1e-9);  // seed eq. 5.1

  r = run({PHYSIO_BIN, "session", "start", "--name", "Bob", "--hr-max", "190", "--url", url, "--db", db.string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("session 1 (started "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("is running"), std::string::npos) << r.err;
  r = run({PHYSIO_BIN, "session", "stop", "7", "--url", url, "--db", db.string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("no session 7"), std::string::npos) << r.err;

  // The simulated analyser breathes every 2 to 4 s; the store commits each second.
  s = wait_for_session(url, db, 1, 20s, [](const nlohmann::json& j) { return j["stored"]["breaths"] >= 3; });
  ASSERT_GE(s["stored"]["breaths"], 3) << s.dump();

  r = run({PHYSIO_BIN, "session", "stop", "1", "--url", url, "--db", db.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(session_json(r)["state"], "stopped");
  r = run({PHYSIO_BIN, "session", "stop", "1", "--url", url, "--db", db.string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("is not running"), std::string::npos) << r.err;

  s = wait_for_session(url, db, 1, 5s, [](const nlohmann::json& j) { return j["state"] == "stopped"; });
  ASSERT_EQ(s["state"], "stopped") << s.dump();
  // What the API says the store holds is what the file holds.
  const auto counts = query(db, "SELECT COUNT(*), TOTAL(vo2_ml_min), MIN(t_s) >= 0 FROM breaths WHERE session_id = 1");
  ASSERT_EQ(counts.size(), 3u);
  EXPECT_EQ(std::stoll(counts[0]), s["stored"]["breaths"].get<long long>());
  EXPECT_NEAR(std::stod(counts[1]), s["stored"]["vo2_sum_ml_min"].get<double>(), 1e-6);
  EXPECT_EQ(counts[2], "1");
  // The raw IMU, one chunk per session second, each of the chip's samples of that second.
  const auto imu = query(db, "SELECT COUNT(*), MIN(sample_count), MAX(t_s) FROM imu_chunks WHERE session_id = 1");
  ASSERT_EQ(imu.size(), 3u);
  EXPECT_GE(std::stoll(imu[0]), 5) << "chunks";
  EXPECT_GT(std::stoll(imu[1]), 0) << "samples in the smallest chunk";
  EXPECT_GE(std::stod(imu[2]), 4.0) << "the last chunk's start, s";
  // The protocol ran for the session: its start is stored as a "cue" class event, with
  // the HRmax the request gave (its zone: 60-80 % of that).
  EXPECT_EQ(query(db, "SELECT json_extract(payload_json, '$.event'), t_s FROM events WHERE session_id = 1 "
                      "AND class = 'cue' ORDER BY seq LIMIT 1"),
            (std::vector<std::string>{"session_started", "0.0"}));
  // The stop is the session's last row.
  EXPECT_EQ(query(db, "SELECT class, json_extract(payload_json, '$.state') FROM events WHERE session_id = 1 "
                      "ORDER BY seq DESC LIMIT 1"),
            (std::vector<std::string>{"session", "stopped"}));

  // The stored session replays: the stages run again on its raw IMU and breaths give its
  // stored phases, strides and cues, byte for byte.
  const std::string replayed = (dir.path() / "replay.ndjson").string();
  r = run({PHYSIO_BIN, "replay", "--db", db.string(), "--session", "1", "--json", replayed});
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  // Every stored breath and IMU sample went through the stages again.
  const auto imu_samples = query(db, "SELECT TOTAL(sample_count) FROM imu_chunks WHERE session_id = 1");
  EXPECT_NE(r.out.find("session 1: " + std::to_string(std::llround(std::stod(imu_samples.at(0)))) + " IMU samples, " +
                       counts[0] + " breaths"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find(": identical"), std::string::npos) << r.out;
  const auto cue_rows = query(db, "SELECT COUNT(*) FROM events WHERE session_id = 1 AND class IN ('cue', 'phase', 'stride')");
  std::ifstream lines(replayed);
  long long n = 0;
  for (std::string line; std::getline(lines, line);) n += nlohmann::json::parse(line, nullptr, false).is_object();
  EXPECT_EQ(std::to_string(n), cue_rows.at(0));
  r = run({PHYSIO_BIN, "replay", "--db", db.string(), "--session", "9"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("no session 9"), std::string::npos) << r.err;

  // Session 2, cut by kill -9 once breaths are committed.
  r = run({PHYSIO_BIN, "session", "start", "--name", "Bob", "--hr-max", "190", "--url", url, "--db", db.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(session_json(r)["id"], 2);
  s = wait_for_session(url, db, 2, 20s, [](const nlohmann::json& j) { return j["stored"]["breaths"] >= 2; });
  const long long committed = s["stored"]["breaths"].get<long long>();
  ASSERT_GE(committed, 2) << s.dump();
  // Health reports the store's last committed sequence number: at least what the session shows.
  const nlohmann::json health = nlohmann::json::parse(run({PHYSIO_BIN, "health", "--url", url}).out, nullptr, false);
  ASSERT_FALSE(health.is_discarded());
  EXPECT_GE(health["store"]["last_committed_seq"].get<long long>(), s["stored"]["last_seq"].get<long long>());
  EXPECT_EQ(health["store"]["disk_full"], false);
  daemon->signal(SIGKILL);
  ASSERT_TRUE(daemon->wait(5s));
  // Restarted as if later than the resume window (session.resume_within_s = 0; a restart
  // within it resumes the session: tests/integration/physiod_kill_test.cpp).
  const fs::path late = dir.path() / "late.json";
  std::ofstream(late) << R"({"session": {"resume_within_s": 0}})";
  std::vector<std::string> late_argv = argv;
  late_argv.insert(late_argv.end(), {"--config", late.string()});
  daemon = std::make_unique<Process>(late_argv);
  url = daemon_url(*daemon);
  ASSERT_FALSE(url.empty()) << daemon->output();
  url.pop_back();
  EXPECT_NE(daemon->output().find("1 session(s) left running by an unclean stop marked interrupted"),
            std::string::npos)
      << daemon->output();
  s = session_json(run({PHYSIO_BIN, "session", "status", "2", "--url", url, "--db", db.string()}));
  EXPECT_EQ(s["state"], "interrupted") << s.dump();
  EXPECT_GE(s["stored"]["breaths"].get<long long>(), committed);
  EXPECT_EQ(query(db, "PRAGMA integrity_check"), (std::vector<std::string>{"ok"}));
  // What the kill left replays: the stored rows are the replay's first ones.
  r = run({PHYSIO_BIN, "replay", "--db", db.string(), "--session", "2"});
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  // And a new session can start.
  r = run({PHYSIO_BIN, "session", "start", "--name", "Cy", "--age", "25", "--url", url, "--db", db.string()});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(session_json(r)["id"], 3);
  // The list, newest first, from the real store: a page of two with its cursor, the next
  // page from it, and the athlete's filter.
  r = run({PHYSIO_BIN, "sessions", "--limit", "2", "--url", url, "--db", db.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json page = nlohmann::json::parse(r.out, nullptr, false);
  ASSERT_EQ(page["sessions"].size(), 2u) << r.out;
  EXPECT_EQ(page["sessions"][0]["id"], 3);
  EXPECT_EQ(page["sessions"][0]["state"], "running");
  EXPECT_EQ(page["sessions"][1]["id"], 2);
  EXPECT_EQ(page["sessions"][1]["state"], "interrupted");
  ASSERT_EQ(page["next_before"], 2);
  r = run({PHYSIO_BIN, "sessions", "--limit", "2", "--before", "2", "--url", url, "--db", db.string()});
  page = nlohmann::json::parse(r.out, nullptr, false);
  ASSERT_EQ(page["sessions"].size(), 1u) << r.out;
  EXPECT_EQ(page["sessions"][0]["id"], 1);
  EXPECT_EQ(page["sessions"][0]["athlete"]["name"], "Ann");
  EXPECT_TRUE(page["next_before"].is_null());
  r = run({PHYSIO_BIN, "sessions", "--athlete", "Bob", "--url", url, "--db", db.string()});
  page = nlohmann::json::parse(r.out, nullptr, false);
  ASSERT_EQ(page["sessions"].size(), 1u) << r.out;
  EXPECT_EQ(page["sessions"][0]["id"], 2);
  r = run({PHYSIO_BIN, "sessions", "--from", "tomorrow", "--url", url, "--db", db.string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("the daemon answered 400: query parameter from must be an RFC 3339 time"), std::string::npos)
      << r.err;

  // A stored row that the stages would not compute is found, and named.
  ASSERT_TRUE(execute(db, "UPDATE events SET payload_json = replace(payload_json, '\"periods\":0', '\"periods\":1') "
                          "WHERE session_id = 1 AND class = 'cue'"));
  r = run({PHYSIO_BIN, "replay", "--db", db.string(), "--session", "1"});
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.out.find(": different"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("stored row "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"periods\":1"), std::string::npos) << r.out;
}


// A stop the API has answered is stored even when SIGTERM follows at once, within the
// time merge's watermark and the store's commit interval: physiod drains its pipeline and
// commits before it exits, so the next start finds the session stopped, not left running
// (which it would resume).
// physiod --simulate on the database `db`, and its URL without the trailing '/' (empty
// when it did not serve).
struct SimulatedDaemon {
  explicit SimulatedDaemon(const fs::path& db)
      : process({PHYSIOD_BIN, "--simulate", "--db", db.string(), "--listen", "127.0.0.1:0"}), url(daemon_url(process)) {
    if (!url.empty()) url.pop_back();
  }
  Process process;
  std::string url;
};

TEST(PhysiodSession, AStopAnsweredJustBeforeSigtermIsStored) {
  TempDir dir;
  const fs::path db = dir.path() / "s.db";
  SimulatedDaemon simulated(db);
  Process& daemon = simulated.process;
  const std::string& url = simulated.url;
  ASSERT_FALSE(url.empty()) << daemon.output();
  RunResult r = run({PHYSIO_BIN, "session", "start", "--name", "Ann", "--age", "30", "--url", url, "--db", db.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::this_thread::sleep_for(1500ms);
  r = run({PHYSIO_BIN, "session", "stop", "1", "--url", url, "--db", db.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  daemon.signal(SIGTERM);
  ASSERT_EQ(daemon.wait(5s), 0) << daemon.output();
  EXPECT_EQ(query(db, "SELECT state, ended_utc IS NOT NULL FROM sessions WHERE id = 1"),
            (std::vector<std::string>{"stopped", "1"}));
  EXPECT_EQ(query(db, "SELECT COUNT(*) FROM events WHERE session_id = 1 AND class = 'session' AND "
                      "json_extract(payload_json, '$.state') = 'stopped'"),
            (std::vector<std::string>{"1"}));
}

// A gateway without a real-time clock boots at its last saved time: a session started
// before the clock is synchronised takes its UTC from the client that started it (the
// request's client_utc), and its end is that start plus the session's duration on the
// monotonic clock. With the clock synchronised the gateway's own is kept.
TEST(PhysiodSession, BeforeTheClockIsSynchronisedTheClientsClockDatesTheSession) {
  TempDir dir;
  const fs::path db = dir.path() / "s.db";
  SimulatedDaemon first(db);
  Process& daemon = first.process;
  const std::string& url = first.url;
  ASSERT_FALSE(url.empty()) << daemon.output();
  const std::string client = "2031-05-06T07:08:09Z";
  RunResult r = run({PHYSIO_BIN, "session", "start", "--name", "Ann", "--age", "30", "--client-utc", client, "--url",
                     url, "--db", db.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json s = session_json(r);
  const bool synchronized = fs::exists("/run/systemd/timesync/synchronized");
  EXPECT_EQ(s["clock_synchronized"], synchronized) << s.dump();
  EXPECT_EQ(s["started_utc_source"], synchronized ? "gateway" : "client") << s.dump();
  if (!synchronized) {
    EXPECT_EQ(s["started_utc"], client) << s.dump();
  }
  std::this_thread::sleep_for(2500ms);
  r = run({PHYSIO_BIN, "session", "stop", "1", "--url", url, "--db", db.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json stopped = session_json(r);
  const auto started = text::parse_utc_text(stopped["started_utc"].get<std::string>());
  const auto ended = text::parse_utc_text(stopped["ended_utc"].get<std::string>());
  ASSERT_TRUE(started && ended) << stopped.dump();
  // 2.5 s of session (speed 1) plus the commands' own time, to the second.
  EXPECT_GE(*ended - *started, 2s) << stopped.dump();
  EXPECT_LE(*ended - *started, 6s) << stopped.dump();
  daemon.signal(SIGTERM);
  ASSERT_EQ(daemon.wait(5s), 0) << daemon.output();
  EXPECT_EQ(query(db, "SELECT started_utc_source, ended_utc FROM sessions WHERE id = 1"),
            (std::vector<std::string>{synchronized ? "gateway" : "client", stopped["ended_utc"].get<std::string>()}));

  // A client clock that cannot be is refused with the member named, before anything is stored.
  SimulatedDaemon second(db);
  Process& again = second.process;
  ASSERT_FALSE(second.url.empty()) << again.output();
  r = run({PHYSIO_BIN, "session", "start", "--name", "Bob", "--age", "30", "--client-utc", "1970-01-01T00:00:00Z",
           "--url", second.url, "--db", db.string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("client_utc 1970-01-01T00:00:00Z is not a plausible time"), std::string::npos) << r.err;
  r = run({PHYSIO_BIN, "session", "start", "--name", "Bob", "--age", "30", "--client-utc", "yesterday", "--url", second.url});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--client-utc takes an RFC 3339 time"), std::string::npos) << r.err;
  EXPECT_EQ(query(db, "SELECT COUNT(*) FROM sessions"), (std::vector<std::string>{"1"}));
  again.signal(SIGTERM);
  EXPECT_EQ(again.wait(5s), 0) << again.output();
}

}  // namespace
}  // namespace physiod::test
