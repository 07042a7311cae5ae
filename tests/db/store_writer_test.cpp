// The writer thread: everything arrives, commits are batched, raw IMU goes first when the
// writer cannot keep up, breaths and events never, and a blocked database loses nothing.
#include "db/store_writer.h"

#include <gtest/gtest.h>

#include <thread>

#include "db/session_reader.h"
#include "db/session_store.h"
#include "tests/db/store_test_data.h"
#include "tests/support/temp_dir.h"

namespace physiod::db {
namespace {

using physiod::test::SimulatedSession;
using physiod::test::TempDir;
using namespace std::chrono_literals;

// Commits happen only at flush() or stop(): the tests do not depend on timing.
constexpr auto kNeverByTime = std::chrono::hours{24};

std::int64_t new_session(const std::filesystem::path& path) {
  Database d = Database::open(path);
  return create_session(d, NewSession{std::nullopt, "2026-12-17T08:00:00Z", "{}", "{}", "test", ""});
}

std::int64_t count(const Database& d, const std::string& sql) {
  auto s = d.prepare(sql);
  EXPECT_TRUE(s.step());
  return s.column_int(0);
}

TEST(StoreWriter, TenSecondsOfSessionAreAllPresentAfterStop) {
  TempDir dir;
  const auto path = dir / "w.db";
  SimulatedSession sim{new_session(path)};
  StoreWriterOptions options;  // the defaults: commit every second
  {
    StoreWriter w(path, options);
    for (int s = 0; s < 10; ++s) sim.push_second(w, s);
    w.push(SessionStateChange{sim.session_id, SessionState::stopped, "2026-12-17T08:00:10Z"});
    w.stop();
    const auto st = w.status();
    EXPECT_EQ(st.last_committed_seq, sim.seq);
    EXPECT_EQ(st.dropped_imu_chunks, 0u);
    EXPECT_EQ(st.rows, static_cast<std::uint64_t>(sim.breaths + sim.events + sim.imu_accepted + 1));
    EXPECT_EQ(st.last_error, "");
    EXPECT_GT(st.wal_bytes_written, 10u * 1125u * kImuChunkSampleBytes);
  }
  const Database d = Database::open(path);
  EXPECT_EQ(d.report().integrity, "ok");
  EXPECT_EQ(read_breaths(d, sim.session_id, 0, 1000).size(), 4u);  // seconds 0, 3, 6, 9
  EXPECT_EQ(read_events(d, sim.session_id, 0, 1000).size(), 20u);
  int chunks = 0;
  for_each_imu_chunk(
      d, sim.session_id,
      [&](const StoredImuChunk& c) {
        const ImuChunk decoded = decode_imu_chunk(c.blob);
        EXPECT_EQ(decoded.samples.size(), 1125u);
        EXPECT_EQ(decoded.samples.front().t_ns, static_cast<std::int64_t>(c.t_s * 1e9));
        ++chunks;
      },
      3);
  EXPECT_EQ(chunks, 10);
  EXPECT_EQ(last_committed_seq(d, sim.session_id), sim.seq);
  EXPECT_EQ(find_session(d, sim.session_id)->state, SessionState::stopped);
  // TRUNCATE checkpoint at the session's end and at stop: the WAL is empty.
  EXPECT_EQ(std::filesystem::file_size(path.string() + "-wal"), 0u);
}

TEST(StoreWriter, CommitsAreBatchedOnePerFlush) {
  TempDir dir;
  const auto path = dir / "w.db";
  SimulatedSession sim{new_session(path)};
  StoreWriterOptions options;
  options.commit_interval = kNeverByTime;
  StoreWriter w(path, options);
  for (int s = 0; s < 5; ++s) sim.push_second(w, s);
  EXPECT_EQ(w.status().commits, 0u);
  EXPECT_TRUE(w.flush());
  EXPECT_EQ(w.status().commits, 1u);
  EXPECT_EQ(w.status().last_committed_seq, sim.seq);
  for (int s = 5; s < 10; ++s) sim.push_second(w, s);
  EXPECT_TRUE(w.flush());
  EXPECT_TRUE(w.flush());  // nothing new: no empty commit
  EXPECT_EQ(w.status().commits, 2u);
  w.stop();
  EXPECT_EQ(w.status().commits, 2u);
  EXPECT_EQ(w.status().rows, static_cast<std::uint64_t>(sim.breaths + sim.events + sim.imu_accepted));
}

TEST(StoreWriter, ASlowWriterDropsImuChunksFirstAndNeverABreathOrEvent) {
  TempDir dir;
  const auto path = dir / "w.db";
  SimulatedSession sim{new_session(path)};
  StoreWriterOptions options;
  options.commit_interval = kNeverByTime;  // the writer falls behind: nothing leaves the queue
  options.imu_queue_limit = 8;
  StoreWriter w(path, options);
  for (int s = 0; s < 30; ++s) sim.push_second(w, s);
  EXPECT_EQ(sim.imu_accepted, 8);
  EXPECT_EQ(sim.imu_refused, 22);
  EXPECT_EQ(w.status().dropped_imu_chunks, 22u);
  EXPECT_EQ(w.status().queued_records, static_cast<std::size_t>(sim.breaths + sim.events));
  w.stop();
  const Database d = Database::open(path);
  EXPECT_EQ(count(d, "SELECT count(*) FROM breaths"), sim.breaths);
  EXPECT_EQ(count(d, "SELECT count(*) FROM events"), sim.events);
  EXPECT_EQ(count(d, "SELECT count(*) FROM imu_chunks"), 8);
  EXPECT_EQ(sim.breaths, 10);
  EXPECT_EQ(sim.events, 60);
}

TEST(StoreWriter, ALockedDatabaseKeepsTheBatchAndWritesItWhenFree) {
  TempDir dir;
  const auto path = dir / "w.db";
  SimulatedSession sim{new_session(path)};
  StoreWriterOptions options;
  options.commit_interval = kNeverByTime;
  options.retry_interval = kNeverByTime;
  StoreWriter w(path, options);
  {
    Database other = Database::open(path);
    other.exec("BEGIN IMMEDIATE");  // another writer holds the lock past the busy timeout
    for (int s = 0; s < 3; ++s) sim.push_second(w, s);
    EXPECT_FALSE(w.flush());
    const auto st = w.status();
    EXPECT_FALSE(st.disk_full);
    EXPECT_NE(st.last_error.find("locked"), std::string::npos) << st.last_error;
    EXPECT_EQ(st.queued_records, static_cast<std::size_t>(sim.breaths + sim.events));
    other.exec("ROLLBACK");
  }
  sim.push_second(w, 3);
  EXPECT_TRUE(w.flush());
  EXPECT_EQ(w.status().last_error, "");
  w.stop();
  const Database d = Database::open(path);
  EXPECT_EQ(count(d, "SELECT count(*) FROM breaths"), sim.breaths);
  EXPECT_EQ(count(d, "SELECT count(*) FROM events"), sim.events);
  EXPECT_EQ(count(d, "SELECT count(*) FROM imu_chunks"), 4);
}

TEST(StoreWriter, ABadRowIsRejectedAloneAndTheRestOfItsBatchCommits) {
  TempDir dir;
  const auto path = dir / "w.db";
  SimulatedSession sim{new_session(path)};
  StoreWriterOptions options;
  options.commit_interval = kNeverByTime;
  StoreWriter w(path, options);
  sim.push_second(w, 0);
  w.push(StoredEvent{sim.session_id, sim.seq, 0.9, "phase", "{}"});  // a seq already used
  sim.push_second(w, 1);
  EXPECT_TRUE(w.flush());
  const auto st = w.status();
  EXPECT_EQ(st.rejected_rows, 1u);
  EXPECT_NE(st.last_error.find("UNIQUE"), std::string::npos) << st.last_error;
  w.stop();
  const Database d = Database::open(path);
  EXPECT_EQ(count(d, "SELECT count(*) FROM events"), sim.events);
}

TEST(StoreWriter, PushAfterStopIsAClearError) {
  TempDir dir;
  const auto path = dir / "w.db";
  StoreWriter w(path, StoreWriterOptions{});
  w.stop();
  EXPECT_THROW(w.push(StoredEvent{}), DbError);
}

TEST(StoreWriter, CommitsWithoutAFlushOnceTheIntervalHasPassed) {
  TempDir dir;
  const auto path = dir / "w.db";
  SimulatedSession sim{new_session(path)};
  StoreWriterOptions options;
  options.commit_interval = std::chrono::milliseconds{10};
  StoreWriter w(path, options);
  sim.push_second(w, 0);
  // Liveness, not speed: the bound is far above the interval.
  constexpr int kPolls = 1000;
  for (int i = 0; i < kPolls && w.status().commits == 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds{10});
  EXPECT_EQ(w.status().commits, 1u);
  EXPECT_EQ(w.status().last_committed_seq, sim.seq);
}

}  // namespace
}  // namespace physiod::db
