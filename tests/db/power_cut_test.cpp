// Power cut: the store is opened through the powercut VFS (tests/db/power_cut_vfs.h),
// transactions are committed until the shim cuts the power at a random write, every
// unsynced write is discarded, and the file is reopened with the normal VFS.
// With synchronous=FULL: integrity ok and every transaction whose COMMIT returned is
// there. With OFF (and NORMAL) the same run loses commits: the shim bites.
#include <gtest/gtest.h>

#include <random>

#include "db/database.h"
#include "db/session_reader.h"
#include "db/session_store.h"
#include "db/store_writer.h"
#include "tests/db/power_cut_vfs.h"
#include "tests/db/store_test_data.h"
#include "tests/support/temp_dir.h"

namespace physiod::db {
namespace {

using physiod::test::PowerCutVfs;
using physiod::test::TempDir;

// Seeds of std::mt19937 for the cut point and the row sizes; each is one run.
constexpr std::uint32_t kSeeds[] = {1, 2, 3, 5, 8, 13, 21, 34, 55, 89};
// The cut lands uniformly between these xWrite counts (after open and schema). A
// transaction writes 1 to ~6 WAL frames, so the first few commits always precede the cut.
constexpr std::uint64_t kMinWritesBeforeCut = 20;
constexpr std::uint64_t kMaxWritesBeforeCut = 1500;
// PASSIVE checkpoint every this many transactions, so that the cut also lands in
// checkpoints (writes to the database file) and WAL restarts.
constexpr int kCheckpointEveryTransactions = 25;
// Row payloads up to a few pages, so that transactions span several WAL frames.
constexpr int kMaxPayloadBytes = 9000;
constexpr int kMaxTransactions = 100000;

struct CutRun {
  std::int64_t last_committed = 0;  // the last i whose COMMIT returned SQLITE_OK
  std::int64_t rows_after = 0;      // rows found after the reboot
  bool prefix = true;               // rows 1..rows_after, none missing in between
  std::string integrity;
};

// What reached the disk of the writes not yet synced at the cut.
enum class Unsynced { all_lost, some_kept };

CutRun run_until_power_cut(const std::filesystem::path& path, Synchronous sync, std::uint32_t seed,
                           Unsynced unsynced = Unsynced::all_lost) {
  PowerCutVfs& vfs = PowerCutVfs::instance();
  vfs.reset();
  std::mt19937 rng(seed);
  std::uniform_int_distribution<std::uint64_t> cut_at(kMinWritesBeforeCut, kMaxWritesBeforeCut);
  std::uniform_int_distribution<int> payload(1, kMaxPayloadBytes);
  CutRun run;
  {
    Database d = Database::open(path, OpenOptions{CheckKind::none, sync, PowerCutVfs::kName});
    d.exec("PRAGMA wal_autocheckpoint = 0");  // checkpoints as the writer does: explicit
    d.exec("CREATE TABLE t (i INTEGER PRIMARY KEY, payload BLOB NOT NULL)");
    vfs.arm(cut_at(rng));
    for (std::int64_t i = 1; i <= kMaxTransactions; ++i) {
      try {
        d.exec("BEGIN IMMEDIATE");
        d.exec("INSERT INTO t VALUES (" + std::to_string(i) + ", randomblob(" + std::to_string(payload(rng)) + "))");
        d.exec("COMMIT");
      } catch (const DbError&) {
        break;  // the power is cut
      }
      run.last_committed = i;
      if (i % kCheckpointEveryTransactions == 0)
        sqlite3_wal_checkpoint_v2(d.handle(), nullptr, SQLITE_CHECKPOINT_PASSIVE, nullptr, nullptr);
    }
    EXPECT_TRUE(vfs.power_is_cut()) << "seed " << seed << ": the run ended before the cut";
  }  // the connection closes on a dead device: its writes fail
  if (unsynced == Unsynced::some_kept)
    vfs.restore_synced_images(rng);
  else
    vfs.restore_synced_images();

  const Database d = Database::open(path);  // the normal VFS, integrity_check
  run.integrity = d.report().integrity;
  auto has_table = d.prepare("SELECT count(*) FROM sqlite_master WHERE name = 't'");
  has_table.step();
  if (has_table.column_int(0) == 0) return run;  // even the table was lost
  auto rows = d.prepare("SELECT i FROM t ORDER BY i");
  while (rows.step()) {
    ++run.rows_after;
    if (rows.column_int(0) != run.rows_after) run.prefix = false;
  }
  return run;
}

TEST(PowerCut, WithSynchronousFullEveryCommittedTransactionSurvives) {
  for (const std::uint32_t seed : kSeeds) {
    TempDir dir;
    const CutRun run = run_until_power_cut(dir / "p.db", Synchronous::full, seed);
    EXPECT_EQ(run.integrity, "ok") << "seed " << seed;
    EXPECT_TRUE(run.prefix) << "seed " << seed;
    EXPECT_GT(run.last_committed, 0) << "seed " << seed;
    EXPECT_GE(run.rows_after, run.last_committed) << "seed " << seed << ": committed transactions lost";
    // At most the one in flight, whose commit frame was written before the cut.
    EXPECT_LE(run.rows_after, run.last_committed + 1) << "seed " << seed;
  }
}

TEST(PowerCut, WithSynchronousFullARandomSubsetOfUnsyncedWritesDoesNoHarm) {
  for (const std::uint32_t seed : kSeeds) {
    TempDir dir;
    const CutRun run = run_until_power_cut(dir / "p.db", Synchronous::full, seed, Unsynced::some_kept);
    EXPECT_EQ(run.integrity, "ok") << "seed " << seed;
    EXPECT_TRUE(run.prefix) << "seed " << seed;
    EXPECT_GE(run.rows_after, run.last_committed) << "seed " << seed << ": committed transactions lost";
    EXPECT_LE(run.rows_after, run.last_committed + 1) << "seed " << seed;
  }
}

TEST(PowerCut, WithSynchronousOffTheShimDetectsLoss) {
  for (const std::uint32_t seed : kSeeds) {
    TempDir dir;
    const CutRun run = run_until_power_cut(dir / "p.db", Synchronous::off, seed);
    EXPECT_GT(run.last_committed, 0) << "seed " << seed;
    EXPECT_LT(run.rows_after, run.last_committed) << "seed " << seed << ": OFF lost nothing, the shim does not bite";
  }
}

TEST(PowerCut, WithSynchronousNormalCommitsSinceTheLastCheckpointAreLost) {
  int runs_with_loss = 0;
  for (const std::uint32_t seed : kSeeds) {
    TempDir dir;
    const CutRun run = run_until_power_cut(dir / "p.db", Synchronous::normal, seed);
    EXPECT_EQ(run.integrity, "ok") << "seed " << seed;  // consistent, only older
    EXPECT_TRUE(run.prefix) << "seed " << seed;
    if (run.rows_after < run.last_committed) ++runs_with_loss;
  }
  // A cut right after a checkpoint loses nothing; most cuts land between checkpoints.
  EXPECT_GT(runs_with_loss, 0) << "NORMAL lost nothing in any run: why FULL, then?";
}

// The writer itself through the shim: everything it reported committed survives.
TEST(PowerCut, TheStoreWriterLosesNothingItReportedCommitted) {
  for (const std::uint32_t seed : kSeeds) {
    TempDir dir;
    const auto path = dir / "w.db";
    PowerCutVfs& vfs = PowerCutVfs::instance();
    vfs.reset();
    std::mt19937 rng(seed);
    std::uniform_int_distribution<std::uint64_t> cut_at(kMinWritesBeforeCut, kMaxWritesBeforeCut);
    std::int64_t session_id = 0;
    {
      Database d = Database::open(path, OpenOptions{CheckKind::none, Synchronous::full, PowerCutVfs::kName});
      session_id = create_session(d, NewSession{std::nullopt, "2026-12-17T08:00:00Z", "{}", "{}", "test", ""});
    }
    std::int64_t reported = 0;
    {
      StoreWriterOptions options;
      options.commit_interval = std::chrono::hours{24};
      options.retry_interval = std::chrono::hours{24};
      options.checkpoint_every_commits = 5;
      options.open.vfs = PowerCutVfs::kName;
      StoreWriter w(path, options);
      physiod::test::SimulatedSession sim{session_id};
      vfs.arm(cut_at(rng));
      for (int s = 0; s < 600 && !vfs.power_is_cut(); ++s) {
        sim.push_second(w, s);
        w.flush();
      }
      EXPECT_TRUE(vfs.power_is_cut()) << "seed " << seed;
      EXPECT_NE(w.status().last_error, "") << "seed " << seed;
      reported = w.status().last_committed_seq;
      EXPECT_EQ(w.status().dropped_imu_chunks, 0u) << "seed " << seed;
      w.stop();
    }
    vfs.restore_synced_images();
    const Database d = Database::open(path);
    EXPECT_EQ(d.report().integrity, "ok") << "seed " << seed;
    EXPECT_GT(reported, 0) << "seed " << seed;
    EXPECT_GE(last_committed_seq(d, session_id), reported) << "seed " << seed;
    // Every seq up to the reported one is in one of the tables (no IMU chunk was dropped).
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
