// The writer thread of the session store: a queue in front of one SQLite connection,
// committing in batches of at most commit_interval of data each.
//
// Durability: the connection runs WAL with synchronous=FULL, so a COMMIT returns only
// after the WAL is fsynced (https://sqlite.org/pragma.html#pragma_synchronous). A power
// cut is a gateway's likeliest fault (the battery runs out, a cable is pulled); with
// NORMAL a WAL database is synced only at checkpoints and may lose every commit since the
// last one (https://sqlite.org/wal.html#performance_considerations). One fsync per second
// of session is the price (bench/store_cost_study.cpp measures it).
//
// Two lanes:
//   - records (breaths, events, model snapshots, final models, state changes): never
//     dropped. The lane has no count limit because it stays small: ~20 breaths, a few
//     dozen events and 24 snapshots per minute of session, so even an hour of a stalled
//     disk holds a few thousand records (a few MB). Producers never block on it.
//   - IMU chunks (one per second, ~42 kB): bounded by imu_queue_limit. When the disk is
//     slower than the data, or full, the incoming chunk is refused (push_imu returns false)
//     and counted in dropped_imu_chunks: raw IMU goes first because the phases, strides and
//     cues derived from it are stored as events.
//
// Disk full (SQLITE_FULL; the unix VFS maps ENOSPC to it) or an I/O error: the batch is
// rolled back and put back at the head of the lanes (nothing committed is touched: the
// failed transaction never reached a commit frame), disk_full is reported, and the batch is
// retried every retry_interval until it commits. A row that is itself bad (a constraint, a
// malformed flag) is rejected alone (counted, last_error names it) and the rest of its
// batch commits.
//
// Checkpoints are explicit (the writer's WAL hook replaces SQLite's auto-checkpoint): a
// PASSIVE one every checkpoint_every_commits commits or when the WAL holds more than
// checkpoint_wal_bytes, and a TRUNCATE one after a session's state turns stopped or
// interrupted, and at stop() (https://sqlite.org/c3ref/wal_checkpoint_v2.html).
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <variant>

#include "db/appender.h"
#include "db/database.h"
#include "db/rows.h"

namespace physiod::db {

struct SessionStateChange {
  std::int64_t session_id = 0;
  SessionState state = SessionState::running;
  std::optional<std::string> ended_utc;
};

using StoreRecord =
    std::variant<StoredBreath, StoredEvent, StoredSnapshot, StoredModel, StoredGrid, SessionStateChange>;

struct StoreWriterOptions {
  // At most this much data per commit: a crash loses at most one interval.
  std::chrono::milliseconds commit_interval{1000};
  // IMU chunks held in memory (queued, or kept while the disk is full): 30 s, ~1.3 MB.
  std::size_t imu_queue_limit = 30;
  // Retry period of a failed commit (disk full, I/O error).
  std::chrono::milliseconds retry_interval{1000};
  // PASSIVE checkpoint every N commits (1 minute of session at one commit per second)...
  int checkpoint_every_commits = 60;
  // ... or when the WAL exceeds this size (4 MiB: ~1.5 min of raw IMU), whichever first.
  std::int64_t checkpoint_wal_bytes = std::int64_t{4} << 20;
  // The daemon runs its quick_check after its socket is open, not here.
  OpenOptions open{CheckKind::none, Synchronous::full, ""};
};

struct StoreWriterStatus {
  std::int64_t last_committed_seq = 0;  // highest seq committed (any session)
  std::uint64_t commits = 0;
  std::uint64_t rows = 0;                // rows committed
  std::uint64_t rejected_rows = 0;       // bad rows refused (last_error says why)
  std::uint64_t dropped_imu_chunks = 0;  // refused because the IMU lane was full
  std::uint64_t wal_bytes_written = 0;   // frames appended to the WAL (page + 24-byte frame header)
  std::uint64_t checkpoints = 0;
  std::size_t queued_records = 0;
  std::size_t queued_imu_chunks = 0;
  double last_commit_s = 0.0;  // duration of the last COMMIT (the fsync), s
  std::string last_error;      // empty when the last commit succeeded
  bool disk_full = false;
};

class StoreWriter {
 public:
  // Opens (and migrates) the database; throws DbError. The thread starts at once.
  StoreWriter(const std::filesystem::path& db_path, const StoreWriterOptions& options);
  ~StoreWriter();  // stop()
  StoreWriter(const StoreWriter&) = delete;
  StoreWriter& operator=(const StoreWriter&) = delete;

  // Queues a record (never dropped). Throws DbError after stop().
  void push(StoreRecord record);
  // Queues an IMU chunk; false (and counted) when the IMU lane is full.
  bool push_imu(StoredImuChunk chunk);

  // Commits everything queued so far now, without waiting for the interval. True once
  // committed; false if the attempt failed (the data stays queued and is retried).
  bool flush();
  // Commits what is queued (one attempt), checkpoints with TRUNCATE, joins the thread.
  // Idempotent. What a failed final attempt could not write is reported in last_error.
  void stop();

  StoreWriterStatus status() const;

 private:
  struct Batch {
    std::deque<StoreRecord> records;
    std::deque<StoredImuChunk> imu;
    std::uint64_t ticket = 0;
  };
  struct Outcome {
    bool ok = false;
    bool disk_full = false;
    std::uint64_t rows = 0;
    std::uint64_t rejected = 0;
    std::int64_t max_seq = 0;
    bool session_ended = false;
    double commit_s = 0.0;
    std::string error;      // why the batch failed (ok false)
    std::string rejection;  // why the last rejected row was refused (ok may be true)
  };

  void run();
  Outcome write(const Batch& batch);
  template <class Row>
  bool write_row(const Row& row, Outcome& out);
  void fail_batch(const DbError& e, Outcome& out);
  // Returns why it failed ("" when done or busy).
  std::string checkpoint(int mode);
  static int on_wal_commit(void* self, sqlite3* db, const char* name, int frames);

  StoreWriterOptions options_;
  Database db_;
  Appender appender_;
  int page_size_bytes_ = 0;

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::condition_variable done_;
  std::deque<StoreRecord> records_;
  std::deque<StoredImuChunk> imu_;
  std::uint64_t submitted_ = 0;       // tickets: one per accepted push
  std::uint64_t committed_ = 0;       // highest ticket committed
  std::uint64_t rounds_started_ = 0;  // writer rounds (take the lanes, write, report)
  std::uint64_t rounds_finished_ = 0;
  bool flush_requested_ = false;
  bool stopping_ = false;
  bool stopped_ = false;
  StoreWriterStatus status_;

  // Writer-thread only (the WAL hook runs inside the writer's COMMIT).
  int wal_frames_ = 0;
  std::uint64_t wal_bytes_ = 0;
  int commits_since_checkpoint_ = 0;
  bool checkpoint_disk_full_ = false;  // the last checkpoint failed with SQLITE_FULL

  std::thread thread_;
};

}  // namespace physiod::db
