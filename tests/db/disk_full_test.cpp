// Disk full on a real filesystem: a 2 MiB tmpfs mounted by the test (the tests run as
// root). The writer is fed until SQLite reports SQLITE_FULL; then everything committed is
// readable and intact, breaths and events wait in memory, and once the filesystem grows
// (remount with 16 MiB) writing resumes with nothing of them lost.
#include <gtest/gtest.h>
#include <sys/mount.h>

#include <cerrno>
#include <cstring>

#include "db/session_reader.h"
#include "db/session_store.h"
#include "db/store_writer.h"
#include "tests/db/store_test_data.h"
#include "tests/support/temp_dir.h"

namespace physiod::db {
namespace {

using physiod::test::SimulatedSession;
using physiod::test::TempDir;

constexpr const char* kSmallSize = "size=2m";  // ~45 s of raw IMU: full within a minute of data
constexpr const char* kLargeSize = "size=16m";
// Seconds of data fed before giving up on filling 2 MiB (it takes about 45).
constexpr int kMaxSecondsToFill = 600;
// Seconds of data fed while the disk is full.
constexpr int kSecondsWhileFull = 20;

class DiskFull : public ::testing::Test {
 protected:
  void SetUp() override {
    mount_point_ = dir_ / "tmpfs";
    std::filesystem::create_directory(mount_point_);
    if (::mount("tmpfs", mount_point_.c_str(), "tmpfs", 0, kSmallSize) != 0) {
      const int err = errno;
      GTEST_SKIP() << "cannot mount a tmpfs at " << mount_point_ << " (" << std::strerror(err)
                   << "): the disk-full test needs root (CAP_SYS_ADMIN)";
    }
    mounted_ = true;
  }
  void TearDown() override {
    if (mounted_) ::umount2(mount_point_.c_str(), MNT_DETACH);
  }
  void grow() {
    ASSERT_EQ(::mount("tmpfs", mount_point_.c_str(), "tmpfs", MS_REMOUNT, kLargeSize), 0) << std::strerror(errno);
  }

  TempDir dir_;
  std::filesystem::path mount_point_;
  bool mounted_ = false;
};

std::int64_t count(sqlite3* db, const std::string& sql) {
  sqlite3_stmt* s = nullptr;
  EXPECT_EQ(sqlite3_prepare_v2(db, sql.c_str(), -1, &s, nullptr), SQLITE_OK) << sqlite3_errmsg(db);
  EXPECT_EQ(sqlite3_step(s), SQLITE_ROW) << sqlite3_errmsg(db);
  const std::int64_t n = sqlite3_column_int64(s, 0);
  sqlite3_finalize(s);
  return n;
}

std::string text(sqlite3* db, const std::string& sql) {
  sqlite3_stmt* s = nullptr;
  EXPECT_EQ(sqlite3_prepare_v2(db, sql.c_str(), -1, &s, nullptr), SQLITE_OK) << sqlite3_errmsg(db);
  EXPECT_EQ(sqlite3_step(s), SQLITE_ROW) << sqlite3_errmsg(db);
  std::string out = reinterpret_cast<const char*>(sqlite3_column_text(s, 0));
  sqlite3_finalize(s);
  return out;
}

TEST_F(DiskFull, ReportedCommittedRowsIntactAndWritingResumesWhenSpaceComesBack) {
  const auto path = mount_point_ / "store.db";
  std::int64_t session_id = 0;
  {
    Database d = Database::open(path);
    session_id = create_session(d, NewSession{std::nullopt, "2026-12-17T08:00:00Z", "{}", "{}", "test", ""});
  }
  StoreWriterOptions options;
  options.commit_interval = std::chrono::hours{24};  // flush() drives the commits
  options.retry_interval = std::chrono::hours{24};
  options.imu_queue_limit = 10;
  StoreWriter w(path, options);
  SimulatedSession sim{session_id};

  int second = 0;
  int breaths_committed = 0;
  int events_committed = 0;
  for (; second < kMaxSecondsToFill; ++second) {
    sim.push_second(w, second);
    if (!w.flush()) break;
    breaths_committed = sim.breaths;
    events_committed = sim.events;
  }
  ASSERT_LT(second, kMaxSecondsToFill) << "2 MiB never filled";
  StoreWriterStatus st = w.status();
  EXPECT_TRUE(st.disk_full) << st.last_error;
  EXPECT_NE(st.last_error.find("disk full"), std::string::npos) << st.last_error;
  const std::int64_t committed_seq = st.last_committed_seq;
  EXPECT_GT(committed_seq, 0);

  // The session goes on: breaths and events keep coming and wait; raw IMU is dropped.
  for (int i = 0; i < kSecondsWhileFull; ++i) {
    sim.push_second(w, ++second);
    EXPECT_FALSE(w.flush());
  }
  st = w.status();
  EXPECT_TRUE(st.disk_full);
  EXPECT_GT(st.dropped_imu_chunks, 0u);
  EXPECT_EQ(st.queued_records,
            static_cast<std::size_t>(sim.breaths - breaths_committed + sim.events - events_committed));

  // While full, what was committed is all there and intact (a second, read-only connection).
  {
    sqlite3* ro = nullptr;
    ASSERT_EQ(sqlite3_open_v2(path.c_str(), &ro, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
    EXPECT_EQ(text(ro, "PRAGMA integrity_check"), "ok");
    EXPECT_EQ(count(ro, "SELECT count(*) FROM breaths"), breaths_committed);
    EXPECT_EQ(count(ro, "SELECT count(*) FROM events"), events_committed);
    EXPECT_EQ(count(ro, "SELECT last_seq FROM sessions WHERE id = " + std::to_string(session_id)), committed_seq);
    sqlite3_close(ro);
  }

  grow();
  EXPECT_TRUE(w.flush()) << w.status().last_error;
  st = w.status();
  EXPECT_FALSE(st.disk_full);
  EXPECT_EQ(st.last_error, "");
  EXPECT_EQ(st.last_committed_seq, sim.seq);
  sim.push_second(w, ++second);
  w.stop();

  const Database d = Database::open(path);
  EXPECT_EQ(d.report().integrity, "ok");
  EXPECT_EQ(count(d.handle(), "SELECT count(*) FROM breaths"), sim.breaths);
  EXPECT_EQ(count(d.handle(), "SELECT count(*) FROM events"), sim.events);
  EXPECT_EQ(
      count(d.handle(), "SELECT count(*) FROM imu_chunks") + static_cast<std::int64_t>(w.status().dropped_imu_chunks),
      sim.imu_accepted + sim.imu_refused);
  EXPECT_EQ(last_committed_seq(d, session_id), sim.seq);
  // The raw IMU kept is contiguous up to where the lane overflowed: one gap, not many.
  int gaps = 0;
  double previous_t_s = -1.0;
  for_each_imu_chunk(d, session_id, [&](const StoredImuChunk& c) {
    if (previous_t_s >= 0.0 && c.t_s != previous_t_s + 1.0) ++gaps;
    previous_t_s = c.t_s;
  });
  EXPECT_EQ(gaps, 1);
}

}  // namespace
}  // namespace physiod::db
