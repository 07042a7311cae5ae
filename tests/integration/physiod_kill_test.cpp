// kill -9 of the real physiod at random moments of a simulated session, each followed by a
// restart (issue 14, crash safety). physiod --simulate --speed 20 runs on one database; a
// session is started with `physio session` and the daemon is killed with SIGKILL a random
// time later (uniform in [0.05, 3] s of wall time, i.e. up to 60 session seconds;
// std::mt19937 seeded with PHYSIOD_KILL_SEED, default 14), restarted at once, killed
// again, and so on: a session lives through the kills until 500 s of it (before the
// protocol's end), then it is stopped and the next one starts.
// Checked each time:
//   - the restarted daemon serves GET /api/v1/health within 2 s of its spawn;
//   - PRAGMA integrity_check is ok;
//   - no committed row lost: health's last_committed_seq H, read just before the kill,
//     and the rows with seq <= H counted then, are all there after the restart;
//   - at most one commit interval lost: the newest stored breath or event is at most 1 s
//     of wall time (20 session seconds), plus the merge's watermark, the threads'
//     scheduling on a loaded machine and one breath interval, behind the kill;
//   - the session resumed (a restart within 60 s of the last commit): the same id,
//     running, a stored "session" event saying resumed, with the time since the last
//     commit (gap_s) at most the commit interval, the restart and the scheduling, and
//     its session clock going on from there (the next kill's lag is measured on it); a
//     session killed before its first commit starts again under its id instead.
// A last restart with session.resume_within_s = 0 (as a restart later than the window)
// finds the session interrupted.
// PHYSIOD_KILLS sets the number of cycles (10 here; bench/kill_study runs 100).
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <thread>

#include "tests/support/daemon.h"
#include "tests/support/process.h"
#include "tests/support/sanitizers.h"
#include "tests/support/sqlite_rows.h"
#include "tests/support/temp_dir.h"

namespace physiod::test {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;
using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

constexpr double kSpeed = kSanitized ? 5.0 : 20.0;
constexpr double kCommitInterval_s = 1.0;  // the store writer's (db/store_writer.h), wall time
constexpr double kWatermark_s = 0.25;      // the pipeline merge's (session_pipeline.h), wall time
constexpr double kScheduling_s = 0.5;      // the threads' scheduling delay on a loaded 2-core machine, wall time
constexpr double kBreath_s = 4.0;          // the virtual athlete's longest breath interval, session time

int env_int(const char* name, int fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::atoi(v) : fallback;
}

// A session's resumed events, as (t_s, gap_s), in seq order.
std::vector<std::pair<double, double>> resumed_events(const fs::path& db, int session) {
  std::vector<std::pair<double, double>> out;
  for (const std::vector<std::string>& row :
       query_rows(db, "SELECT t_s, payload_json FROM events WHERE session_id = " + std::to_string(session) +
                          " AND class = 'session' ORDER BY seq")) {
    const json p = json::parse(row[1], nullptr, false);
    if (!p.is_discarded() && p.value("resumed", false)) out.emplace_back(std::stod(row[0]), p["gap_s"].get<double>());
  }
  return out;
}

TEST(PhysiodKill, RandomKillsLoseNoCommittedRowAndTheSessionResumes) {
  const int kills = env_int("PHYSIOD_KILLS", 10);
  std::mt19937 rng(static_cast<std::uint32_t>(env_int("PHYSIOD_KILL_SEED", 14)));
  std::uniform_real_distribution<double> wait_s(0.05, 3.0);
  TempDir dir;
  const fs::path db = dir.path() / "k.db";
  const std::vector<std::string> argv{PHYSIOD_BIN, "--simulate", "--speed", std::to_string(kSpeed), "--db", db.string(),
                                      "--listen", "127.0.0.1:0"};
  double worst_serve_s = 0, worst_lag_s = 0, worst_gap_s = 0;
  long long kept_rows = 0;
  int session = 0, resumes = 0, total_resumes = 0;  // the live session, and its resumes so far
  int restarts = 0;                                  // sessions killed before their first commit
  bool stored_before_restart = false;                // the killed session had rows committed
  for (int k = 1; k <= kills; ++k) {
    SCOPED_TRACE("cycle " + std::to_string(k));
    const auto spawned = Clock::now();
    auto daemon = std::make_unique<Process>(argv);
    std::string url = daemon_url(*daemon);
    ASSERT_FALSE(url.empty()) << daemon->output();
    url.pop_back();
    ASSERT_FALSE(device_health(url, "imu").is_null());
    const double serve_s = std::chrono::duration<double>(Clock::now() - spawned).count();
    worst_serve_s = std::max(worst_serve_s, serve_s);
    EXPECT_LT(serve_s, 2.0);
    // The session's time at the spawn: 0 at its start, then where the resume put it.
    double session_at_spawn_s = 0.0;
    if (session > 0) {
      EXPECT_EQ(query(db, "PRAGMA integrity_check"), (std::vector<std::string>{"ok"}));
      const json s = session_json(run({PHYSIO_BIN, "session", "status", std::to_string(session), "--url", url, "--db", db.string()}));
      EXPECT_TRUE(s["state"] == "running" || s["state"] == "recovering") << s.dump();
    }
    if (session > 0 && !stored_before_restart) {
      // Killed before its first row was committed: the session starts again under its id,
      // its clock at 0 a moment after the spawn (0 here: an upper bound of its time).
      ++restarts;
    } else if (session > 0) {
      // The resume's event, committed within a commit interval.
      std::vector<std::pair<double, double>> resumed;
      for (const auto until = Clock::now() + 3s; Clock::now() < until; std::this_thread::sleep_for(50ms))
        if ((resumed = resumed_events(db, session)).size() == static_cast<std::size_t>(resumes + 1)) break;
      ASSERT_EQ(resumed.size(), static_cast<std::size_t>(resumes + 1)) << daemon->output();
      ++resumes;
      ++total_resumes;
      session_at_spawn_s = resumed.back().first;
      const double gap_wall_s = resumed.back().second / kSpeed;
      worst_gap_s = std::max(worst_gap_s, gap_wall_s);
      EXPECT_LE(gap_wall_s, kCommitInterval_s + 2.0 + kScheduling_s) << "since the last commit, wall time";
    }
    // A session lives through kills until 500 s of it (the protocol ends at 720 s and the
    // recovery stops it at 840 s); then it is stopped and the next one starts.
    if (session > 0 && session_at_spawn_s > 500.0) {
      const RunResult stop = run({PHYSIO_BIN, "session", "stop", std::to_string(session), "--url", url, "--db", db.string()});
      EXPECT_EQ(stop.exit_code, 0) << stop.err;
      wait_for_session(url, db, session, 20s, [](const json& j) { return j["state"] == "stopped"; });
    }
    if (session == 0 || session_at_spawn_s > 500.0) {
      const RunResult start = run({PHYSIO_BIN, "session", "start", "--name", "K", "--age", "30", "--url", url, "--db", db.string()});
      ASSERT_EQ(start.exit_code, 0) << start.err;
      EXPECT_EQ(session_json(start)["id"], session + 1);
      ++session;
      resumes = 0;
      session_at_spawn_s = -std::chrono::duration<double>(Clock::now() - spawned).count() * kSpeed;
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(wait_s(rng)));
    // The last committed seq, then the rows up to it, then the kill at once.
    const json health = json::parse(run({PHYSIO_BIN, "health", "--url", url}).out, nullptr, false);
    ASSERT_FALSE(health.is_discarded());
    const long long h = health["store"]["last_committed_seq"].get<long long>();
    const long long before = session_rows_up_to(db, session, h);
    daemon->signal(SIGKILL);
    // An upper bound: the resume set the clock a little after the spawn.
    const double killed_at_s =
        session_at_spawn_s + std::chrono::duration<double>(Clock::now() - spawned).count() * kSpeed;
    ASSERT_TRUE(daemon->wait(5s));

    EXPECT_EQ(query(db, "PRAGMA integrity_check"), (std::vector<std::string>{"ok"}));
    EXPECT_EQ(session_rows_up_to(db, session, h), before) << "seq <= " << h;
    kept_rows += before;
    const std::string of_session = " WHERE session_id = " + std::to_string(session);
    const std::vector<std::string> newest =
        query(db, "SELECT MAX(t) FROM (SELECT MAX(t_s) AS t FROM events" + of_session +
                      " UNION ALL SELECT MAX(t_s) FROM breaths" + of_session + ")");
    const double newest_s = newest.empty() || newest[0].empty() ? 0.0 : std::stod(newest[0]);
    const std::vector<std::string> last_seq =
        query(db, "SELECT last_seq FROM sessions WHERE id = " + std::to_string(session));
    ASSERT_FALSE(last_seq.empty());
    stored_before_restart = last_seq[0] != "0";
    const double lag_s = killed_at_s - newest_s;
    worst_lag_s = std::max(worst_lag_s, lag_s);
    EXPECT_LE(lag_s, (kCommitInterval_s + kWatermark_s + kScheduling_s) * kSpeed + kBreath_s)
        << "killed at session " << killed_at_s << " s, newest stored row at " << newest_s << " s";
  }
  // A restart later than the window: the session is interrupted, its rows kept.
  const fs::path config = dir.path() / "late.json";
  std::ofstream(config) << R"({"session": {"resume_within_s": 0}})";
  std::vector<std::string> late_argv = argv;
  late_argv.insert(late_argv.end(), {"--config", config.string()});
  Process last(late_argv);
  std::string url = daemon_url(last);
  ASSERT_FALSE(url.empty()) << last.output();
  url.pop_back();
  const json s = session_json(run({PHYSIO_BIN, "session", "status", std::to_string(session), "--url", url, "--db", db.string()}));
  EXPECT_EQ(s["state"], "interrupted") << s.dump();
  const std::vector<std::string> rows = query(db, "SELECT last_seq FROM sessions WHERE id = " + std::to_string(session));
  ASSERT_FALSE(rows.empty());
  EXPECT_GE(session_rows_up_to(db, session, std::stoll(rows[0])), 1);
  std::printf("[ measured ] %d kills at %.0fx in %d sessions: integrity ok, the committed rows all kept (%lld "
              "counted over the kills); served again within %.2f s at worst; %d resumes, each at most %.2f s of wall time "
              "after the last commit, %d restarts of a session killed before its first commit; newest stored row at "
              "most %.1f session s (%.2f s wall) behind the kill\n",
              kills, kSpeed, session, kept_rows, worst_serve_s, total_resumes, worst_gap_s, restarts, worst_lag_s,
              worst_lag_s / kSpeed);
}

}  // namespace
}  // namespace physiod::test
