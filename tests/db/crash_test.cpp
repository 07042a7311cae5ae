// Crash (kill -9) of a process writing through the StoreWriter, at a random moment: the
// database is intact and holds everything the writer had reported committed. (kill -9
// does not test fsync, the power-cut test does; this tests that no committed row depends
// on the process living on, e.g. on a checkpoint or a close.)
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <random>

#include "db/session_store.h"
#include "db/store_writer.h"
#include "tests/db/store_test_data.h"
#include "tests/support/temp_dir.h"

namespace physiod::db {
namespace {

using physiod::test::TempDir;

// Seeds of std::mt19937 for the number of commits before the kill; each is one run.
constexpr std::uint32_t kSeeds[] = {7, 11, 17, 23, 29};
constexpr int kMaxCommitsBeforeKill = 40;

// The child: writes session-seconds for ever, one commit each, and reports every committed
// seq on the pipe (8 bytes, host order). It never returns. When the parent has read the
// report it waits for, the child is already writing the next second: the kill lands in it.
[[noreturn]] void write_until_killed(const std::filesystem::path& path, std::int64_t session_id, int report_fd) {
  try {
    StoreWriterOptions options;
    options.commit_interval = std::chrono::hours{24};
    StoreWriter w(path, options);
    physiod::test::SimulatedSession sim{session_id};
    for (int s = 0;; ++s) {
      sim.push_second(w, s);
      if (!w.flush()) _exit(2);
      const std::int64_t seq = w.status().last_committed_seq;
      if (write(report_fd, &seq, sizeof seq) != static_cast<ssize_t>(sizeof seq)) _exit(3);
    }
  } catch (...) {
    _exit(4);
  }
}

TEST(Crash, AKilledWriterLosesNothingItReportedCommitted) {
  for (const std::uint32_t seed : kSeeds) {
    TempDir dir;
    const auto path = dir / "k.db";
    std::int64_t session_id = 0;
    {
      Database d = Database::open(path);
      session_id = create_session(d, NewSession{std::nullopt, "2026-12-17T08:00:00Z", "{}", "{}", "test", ""});
    }
    std::mt19937 rng(seed);
    const int commits_before_kill = std::uniform_int_distribution<int>(1, kMaxCommitsBeforeKill)(rng);
    int fds[2];
    ASSERT_EQ(pipe(fds), 0);
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      close(fds[0]);
      write_until_killed(path, session_id, fds[1]);
    }
    close(fds[1]);
    std::int64_t reported = 0;
    for (int i = 0; i < commits_before_kill; ++i) {
      std::int64_t seq = 0;
      ASSERT_EQ(read(fds[0], &seq, sizeof seq), static_cast<ssize_t>(sizeof seq)) << "seed " << seed;
      reported = seq;
    }
    ASSERT_EQ(kill(child, SIGKILL), 0);
    int status = 0;
    ASSERT_EQ(waitpid(child, &status, 0), child);
    EXPECT_TRUE(WIFSIGNALED(status)) << "seed " << seed << ": the writer ended by itself, status " << status;
    close(fds[0]);

    const Database d = Database::open(path);
    EXPECT_EQ(d.report().integrity, "ok") << "seed " << seed;
    EXPECT_GE(last_committed_seq(d, session_id), reported) << "seed " << seed;
    auto present = d.prepare(
        "SELECT count(*) FROM (SELECT seq FROM breaths WHERE session_id = ?1 AND seq <= ?2 UNION ALL "
        "SELECT seq FROM events WHERE session_id = ?1 AND seq <= ?2 UNION ALL "
        "SELECT seq FROM imu_chunks WHERE session_id = ?1 AND seq <= ?2)");
    present.bind(1, session_id).bind(2, reported);
    ASSERT_TRUE(present.step());
    EXPECT_EQ(present.column_int(0), reported) << "seed " << seed;
  }
}

}  // namespace
}  // namespace physiod::db
