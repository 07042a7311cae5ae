// physio backup while physiod --simulate writes a session (issue 18): the copy passes
// PRAGMA integrity_check and holds every row committed before it began (health's
// last_committed_seq read just before), and the daemon goes on writing; bad destinations
// are refused with one line.
#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "tests/support/daemon.h"
#include "tests/support/process.h"
#include "tests/support/sqlite_rows.h"
#include "tests/support/temp_dir.h"

namespace physiod::test {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;
using json = nlohmann::json;

TEST(PhysioBackup, ACopyWhilePhysiodWritesHoldsEveryCommittedRow) {
  TempDir dir;
  const fs::path db = dir.path() / "s.db", copy = dir.path() / "backup.db";
  Process daemon({PHYSIOD_BIN, "--simulate", "--speed", "20", "--db", db.string(), "--listen", "127.0.0.1:0"});
  std::string url = daemon_url(daemon);
  ASSERT_FALSE(url.empty()) << daemon.output();
  url.pop_back();
  ASSERT_EQ(run({PHYSIO_BIN, "session", "start", "--name", "B", "--age", "30", "--url", url, "--db", db.string()}).exit_code, 0);
  std::ofstream(copy) << "an older backup";  // replaced whole
  for (int round = 0; round < 3; ++round) {
    SCOPED_TRACE("round " + std::to_string(round));
    std::this_thread::sleep_for(1500ms);  // 30 session seconds more
    const json health = json::parse(run({PHYSIO_BIN, "health", "--url", url}).out, nullptr, false);
    ASSERT_FALSE(health.is_discarded());
    const long long h = health["store"]["last_committed_seq"].get<long long>();
    const long long committed = session_rows_up_to(db, 1, h);
    ASSERT_GT(committed, 0);
    const RunResult r = run({PHYSIO_BIN, "backup", "--db", db.string(), copy.string()});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("integrity ok"), std::string::npos) << r.out;
    EXPECT_FALSE(fs::exists(copy.string() + "-wal"));  // one file, before anything opens it
    EXPECT_EQ(query(copy, "PRAGMA integrity_check"), (std::vector<std::string>{"ok"}));
    EXPECT_EQ(session_rows_up_to(copy, 1, h), committed) << "seq <= " << h;
  }
  // The daemon wrote on: rows beyond the last copy.
  std::this_thread::sleep_for(1500ms);
  const std::vector<std::string> copied = query(copy, "SELECT last_seq FROM sessions WHERE id = 1");
  const std::vector<std::string> now = query(db, "SELECT last_seq FROM sessions WHERE id = 1");
  ASSERT_FALSE(copied.empty());
  ASSERT_FALSE(now.empty());
  EXPECT_GT(std::stoll(now[0]), std::stoll(copied[0]));

  RunResult r = run({PHYSIO_BIN, "backup", "--db", db.string(), dir.path().string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("is not a regular file"), std::string::npos) << r.err;
  r = run({PHYSIO_BIN, "backup", "--db", (dir.path() / "none.db").string(), copy.string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("no database file"), std::string::npos) << r.err;
  EXPECT_EQ(query(copy, "PRAGMA integrity_check"), (std::vector<std::string>{"ok"}));  // the last copy stands
}

}  // namespace
}  // namespace physiod::test
