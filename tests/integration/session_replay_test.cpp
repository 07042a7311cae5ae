// A recorded session replayed as a regression test (issue 14, "Replay"; gpsd's replayed
// device logs): tests/regress/simulated_session.db holds a session that physiod --simulate
// ran and stored, 240 s of it at 20 times real time with the IMU bus dropped for 2 s at
// 100 s and the live cleaning's outliers in it. `physio replay` runs the stages of this
// build on its stored raw IMU and breaths, and every stride, phase, cue and model it
// recomputes is compared with the stored ones, in the order they were made: any change of
// what the stages compute (phase detector, protocol controller, live identification,
// whole-session fits) shows here, naming the first row that differs. Bit for bit within
// the build that recorded it (`physio replay` says identical); across builds (the
// sanitizers' -O1 without -march=native, another machine) floating-point contraction and
// vector widths change the last bits, so the classes, times and texts must be equal and
// every number within 1e-6 of the stored one (relative; 1e-9 absolute near zero). The
// whole-session models are the exception: their hyperparameters come from an optimiser
// that stops on a relative change of -2 log L below 1e-7 (identification/optimize.h), and
// the marginal likelihood is flat along the kernel's scale c, so the last bits move the
// stopping point: measured between the release and sanitize builds, c by 0.18 %, the gain
// by 0.05 %, the impulse response by 5e-5 of its peak, the evaluations 21 against 33.
// There: scalars within 1e-2, each response within 1e-3 of its own peak, the count of
// evaluations not compared. After a deliberate change, record it again with
// scripts/regress-regenerate (PHYSIOD_REGENERATE=1 for this suite) and review the diff.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <vector>

#include "tests/support/daemon.h"
#include "tests/support/process.h"
#include "tests/support/sqlite_rows.h"
#include "tests/support/temp_dir.h"

namespace physiod::test {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

constexpr double kSpeed = 20.0;
constexpr double kSession_s = 240.0;

using json = nlohmann::json;

struct Tolerance {
  double scalar = 1e-6;      // relative (1e-9 absolute near zero)
  double of_peak = 0.0;      // arrays of numbers: within this fraction of their largest |value|; 0: as scalars
  bool count_evaluations = true;
};

// Equal, numbers within the tolerance; where the first difference is.
bool near(const json& a, const json& b, const std::string& at, const Tolerance& tol, std::string& where) {
  if (a.is_number() && b.is_number()) {
    const double x = a.get<double>(), y = b.get<double>();
    if (std::abs(x - y) <= std::max(1e-9, tol.scalar * std::max(std::abs(x), std::abs(y)))) return true;
  } else if (a.is_object() && b.is_object() && a.size() == b.size()) {
    for (auto it = a.begin(); it != a.end(); ++it) {
      if (!tol.count_evaluations && it.key() == "evaluations") continue;
      if (!b.contains(it.key()) || !near(*it, b[it.key()], at + "." + it.key(), tol, where)) return false;
    }
    return true;
  } else if (a.is_array() && b.is_array() && a.size() == b.size()) {
    const bool numbers = tol.of_peak > 0.0 && !a.empty() && a[0].is_number();
    double peak = 0.0;
    if (numbers)
      for (const json& v : a) peak = std::max(peak, std::abs(v.get<double>()));
    for (std::size_t i = 0; i < a.size(); ++i) {
      const std::string here = at + "[" + std::to_string(i) + "]";
      if (numbers && b[i].is_number()) {
        if (std::abs(a[i].get<double>() - b[i].get<double>()) <= std::max(1e-9, tol.of_peak * peak)) continue;
        where = here + ": " + a[i].dump() + " against " + b[i].dump() + " (peak " + std::to_string(peak) + ")";
        return false;
      }
      if (!near(a[i], b[i], here, tol, where)) return false;
    }
    return true;
  } else if (a == b) {
    return true;
  }
  where = at + ": " + a.dump() + " against " + b.dump();
  return false;
}

fs::path recorded() { return fs::path(PHYSIOD_SOURCE_DIR) / "tests" / "regress" / "simulated_session.db"; }

// Runs physiod --simulate on a new file, one session of kSession_s, and moves the file to
// `to` once the daemon has closed it (its WAL checkpointed into it).
void record(const fs::path& to) {
  TempDir dir;
  const fs::path db = dir.path() / "s.db";
  Process daemon({PHYSIOD_BIN, "--simulate", "--speed", std::to_string(kSpeed), "--simulate-bus-drop", "100:2", "--db",
                  db.string(), "--listen", "127.0.0.1:0"});
  std::string url = daemon_url(daemon);
  ASSERT_FALSE(url.empty()) << daemon.output();
  url.pop_back();
  ASSERT_EQ(wait_for_device(url, "imu", 20s, [](const nlohmann::json& d) { return d["state"] == "streaming"; })["state"],
            "streaming");
  const RunResult start = run({PHYSIO_BIN, "session", "start", "--name", "Regress", "--age", "30", "--mass-kg", "70",
                               "--url", url, "--db", db.string()});
  ASSERT_EQ(start.exit_code, 0) << start.err;
  std::this_thread::sleep_for(std::chrono::duration<double>(kSession_s / kSpeed));
  ASSERT_EQ(run({PHYSIO_BIN, "session", "stop", "1", "--url", url, "--db", db.string()}).exit_code, 0);
  wait_for_session(url, db, 1, 30s, [](const nlohmann::json& j) { return j["state"] == "stopped"; });
  daemon.signal(SIGTERM);
  ASSERT_TRUE(daemon.wait(10s));
  fs::copy_file(db, to, fs::copy_options::overwrite_existing);
  std::printf("[ regenerated ] %s\n", to.c_str());
}

TEST(SessionReplay, TheRecordedSessionReplaysIdentically) {
  if (std::getenv("PHYSIOD_REGENERATE")) record(recorded());
  ASSERT_TRUE(fs::exists(recorded())) << recorded() << " missing: run scripts/regress-regenerate";
  TempDir dir;
  const fs::path db = dir.path() / "s.db";  // replay reads a copy: the committed file stays as it is
  fs::copy_file(recorded(), db);
  // What the recording must hold to test anything: a stopped session, outliers, the gap.
  EXPECT_EQ(query(db, "SELECT state FROM sessions WHERE id = 1"), (std::vector<std::string>{"stopped"}));
  const std::vector<std::string> outliers =
      query(db, "SELECT COUNT(*) FROM breaths WHERE session_id = 1 AND verdict = 'outlier'");
  ASSERT_FALSE(outliers.empty());
  EXPECT_GT(std::stoi(outliers[0]), 0);
  EXPECT_EQ(query(db, "SELECT COUNT(*) FROM events WHERE session_id = 1 AND class = 'device' AND "
                      "payload_json LIKE '%gap of%'"),
            (std::vector<std::string>{"1"}));
  EXPECT_EQ(query(db, "SELECT COUNT(*) FROM models WHERE session_id = 1 AND kind = 'whole_session'"),
            (std::vector<std::string>{"2"}));
  const fs::path replayed = dir.path() / "replayed.ndjson";
  const RunResult r = run({PHYSIO_BIN, "replay", "--db", db.string(), "--session", "1", "--json", replayed.string()});
  ASSERT_TRUE(r.exit_code == 0 || r.out.find(": different") != std::string::npos) << r.out << r.err;
  std::printf("[ measured ] %s", r.out.substr(0, r.out.find('\n') + 1).c_str());

  // The stored rows the replay compares, in the order they were made (one seq for all).
  std::vector<json> stored;
  for (const std::vector<std::string>& row : query_rows(
           db, "SELECT t_s, class, payload_json FROM (SELECT seq, t_s, class, payload_json FROM events "
               "WHERE session_id = 1 AND class IN ('stride', 'phase', 'cue') "
               "UNION ALL SELECT seq, t_s, 'model', json FROM model_snapshots WHERE session_id = 1 "
               "UNION ALL SELECT seq, (SELECT t_s FROM events WHERE session_id = 1 AND class = 'session' AND "
               "json_extract(payload_json, '$.state') = 'stopped'), 'final_model', json FROM models "
               "WHERE session_id = 1 AND kind = 'whole_session') ORDER BY seq"))
    stored.push_back(json{{"t_s", std::stod(row[0])}, {"class", row[1]}, {"payload", json::parse(row[2])}});
  std::vector<json> again;
  std::ifstream in(replayed);
  for (std::string line; std::getline(in, line);) again.push_back(json::parse(line));
  ASSERT_EQ(again.size(), stored.size()) << r.out;
  EXPECT_GT(stored.size(), 50u);
  for (std::size_t i = 0; i < stored.size(); ++i) {
    std::string where;
    const bool final_model = stored[i]["class"] == "final_model";
    const Tolerance tol = final_model ? Tolerance{1e-2, 1e-3, false} : Tolerance{};
    ASSERT_TRUE(near(again[i], stored[i], "row " + std::to_string(i), tol, where)) << where;
  }
}

}  // namespace
}  // namespace physiod::test
