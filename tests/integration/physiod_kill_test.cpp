// kill -9 of the real physiod at random moments of simulated sessions, each followed by a
// restart (issue 14, crash safety). Each cycle: physiod --simulate --speed 20 starts on
// the same database, a session is started with `physio session`, the daemon is killed
// with SIGKILL a random time later (uniform in [0.05, 3] s of wall time, i.e. up to 60
// session seconds; std::mt19937 seeded with PHYSIOD_KILL_SEED, default 14), and restarted.
// Checked each time:
//   - the restarted daemon serves GET /api/v1/health within 2 s of its spawn;
//   - PRAGMA integrity_check is ok;
//   - no committed row lost: health's last_committed_seq H, read just before the kill,
//     and the rows with seq <= H counted then, are all there after the restart;
//   - at most one commit interval lost: the newest stored breath or event is at most 1 s
//     of wall time (20 session seconds), plus the merge's watermark, the threads'
//     scheduling on a loaded machine and one breath interval, behind the kill;
//   - the killed session is found interrupted (a restart does not resume it: see the
//     README, "Crash safety").
// PHYSIOD_KILLS sets the number of cycles (10 here; bench/kill_study runs 100).
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <cstdlib>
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

TEST(PhysiodKill, RandomKillsLoseNoCommittedRowAndServeAgainWithinTwoSeconds) {
  const int kills = env_int("PHYSIOD_KILLS", 10);
  std::mt19937 rng(static_cast<std::uint32_t>(env_int("PHYSIOD_KILL_SEED", 14)));
  std::uniform_real_distribution<double> wait_s(0.05, 3.0);
  TempDir dir;
  const fs::path db = dir.path() / "k.db";
  const std::vector<std::string> argv{PHYSIOD_BIN, "--simulate", "--speed", std::to_string(kSpeed), "--db", db.string(),
                                      "--listen", "127.0.0.1:0"};
  double worst_serve_s = 0, worst_lag_s = 0;
  long long total_rows = 0;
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
    if (k > 1) {  // the previous cycle's session, killed: interrupted, its rows all there
      EXPECT_EQ(query(db, "PRAGMA integrity_check"), (std::vector<std::string>{"ok"}));
      const json s = session_json(run({PHYSIO_BIN, "session", "status", std::to_string(k - 1), "--url", url}));
      EXPECT_EQ(s["state"], "interrupted") << s.dump();
    }

    const RunResult start = run({PHYSIO_BIN, "session", "start", "--name", "K" + std::to_string(k), "--age", "30",
                                 "--url", url});
    ASSERT_EQ(start.exit_code, 0) << start.err;
    const auto started = Clock::now();
    EXPECT_EQ(session_json(start)["id"], k);
    std::this_thread::sleep_for(std::chrono::duration<double>(wait_s(rng)));
    // The last committed seq, then the rows up to it, then the kill at once.
    const json health = json::parse(run({PHYSIO_BIN, "health", "--url", url}).out, nullptr, false);
    ASSERT_FALSE(health.is_discarded());
    const long long h = health["store"]["last_committed_seq"].get<long long>();
    const long long before = session_rows_up_to(db, k, h);
    daemon->signal(SIGKILL);
    const double killed_at_s = std::chrono::duration<double>(Clock::now() - started).count() * kSpeed;
    ASSERT_TRUE(daemon->wait(5s));

    EXPECT_EQ(query(db, "PRAGMA integrity_check"), (std::vector<std::string>{"ok"}));
    EXPECT_EQ(session_rows_up_to(db, k, h), before) << "seq <= " << h;
    total_rows += before;
    const std::string of_k = " WHERE session_id = " + std::to_string(k);
    const std::vector<std::string> newest =
        query(db, "SELECT MAX(t) FROM (SELECT MAX(t_s) AS t FROM events" + of_k + " UNION ALL SELECT MAX(t_s) FROM breaths" + of_k + ")");
    const double newest_s = newest.empty() || newest[0].empty() ? 0.0 : std::stod(newest[0]);
    const double lag_s = killed_at_s - newest_s;
    worst_lag_s = std::max(worst_lag_s, lag_s);
    EXPECT_LE(lag_s, (kCommitInterval_s + kWatermark_s + kScheduling_s) * kSpeed + kBreath_s)
        << "killed at session " << killed_at_s << " s, newest stored row at " << newest_s << " s";
  }
  // The last cycle's session, after one more restart.
  Process last(argv);
  std::string url = daemon_url(last);
  ASSERT_FALSE(url.empty()) << last.output();
  url.pop_back();
  const json s = session_json(run({PHYSIO_BIN, "session", "status", std::to_string(kills), "--url", url}));
  EXPECT_EQ(s["state"], "interrupted") << s.dump();
  std::printf("[ measured ] %d kills at %.0fx: integrity ok, %lld committed rows all kept; served again within %.2f s "
              "at worst; newest stored row at most %.1f session s (%.2f s wall) behind the kill\n",
              kills, kSpeed, total_rows, worst_serve_s, worst_lag_s, worst_lag_s / kSpeed);
}

}  // namespace
}  // namespace physiod::test
