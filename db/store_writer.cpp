// The writer thread: batching, durability, disk-full handling, checkpoints.
#include "db/store_writer.h"

#include <cerrno>
#include <type_traits>
#include <utility>

namespace physiod::db {
namespace {

// A failure that is the row's own (it would fail again on retry): refuse that row alone.
// Anything else (disk full, I/O error, busy, out of memory) is the storage's: keep the
// whole batch and retry it.
bool is_row_fault(int code) {
  switch (code & 0xff) {
    case SQLITE_CONSTRAINT:
    case SQLITE_MISMATCH:
    case SQLITE_TOOBIG:
    case SQLITE_RANGE:
    case SQLITE_ERROR:
      return true;
    default:
      return false;
  }
}

// The WAL frame header: https://sqlite.org/fileformat2.html#walformat (24 bytes per frame).
constexpr int kWalFrameHeaderBytes = 24;

}  // namespace

StoreWriter::StoreWriter(const std::filesystem::path& db_path, const StoreWriterOptions& options)
    : options_(options), db_(Database::open(db_path, options.open)), appender_(db_) {
  // The WAL file is truncated back to this size after a checkpoint resets it, so that a
  // burst does not leave a large file behind (https://sqlite.org/pragma.html#pragma_journal_size_limit).
  db_.exec("PRAGMA journal_size_limit = " + std::to_string(options_.checkpoint_wal_bytes));
  {
    auto ps = db_.prepare("PRAGMA page_size");
    page_size_bytes_ = ps.step() ? static_cast<int>(ps.column_int(0)) : 0;
  }
  // Replaces the auto-checkpoint (sqlite3_wal_autocheckpoint is itself a WAL hook).
  sqlite3_wal_hook(db_.handle(), &StoreWriter::on_wal_commit, this);
  thread_ = std::thread(&StoreWriter::run, this);
}

StoreWriter::~StoreWriter() { stop(); }

int StoreWriter::on_wal_commit(void* self, sqlite3*, const char*, int frames) {
  auto* w = static_cast<StoreWriter*>(self);
  // After a checkpoint the WAL restarts from its beginning: fewer frames than before.
  const int added = frames >= w->wal_frames_ ? frames - w->wal_frames_ : frames;
  w->wal_frames_ = frames;
  w->wal_bytes_ +=
      static_cast<std::uint64_t>(added) * static_cast<std::uint64_t>(w->page_size_bytes_ + kWalFrameHeaderBytes);
  return SQLITE_OK;
}

void StoreWriter::push(StoreRecord record) {
  std::lock_guard lk(mutex_);
  if (stopping_) throw DbError("database " + db_.path().string() + ": the store writer is stopped");
  records_.push_back(std::move(record));
  ++submitted_;
  status_.queued_records = records_.size();
}

bool StoreWriter::push_imu(StoredImuChunk chunk) {
  std::lock_guard lk(mutex_);
  if (stopping_) throw DbError("database " + db_.path().string() + ": the store writer is stopped");
  if (imu_.size() >= options_.imu_queue_limit) {
    ++status_.dropped_imu_chunks;
    return false;
  }
  imu_.push_back(std::move(chunk));
  ++submitted_;
  status_.queued_imu_chunks = imu_.size();
  return true;
}

bool StoreWriter::flush() {
  std::unique_lock lk(mutex_);
  if (stopped_) return submitted_ == committed_;
  const std::uint64_t ticket = submitted_;
  if (committed_ >= ticket) return true;
  // A round that starts after this call takes everything pushed before it (a round in
  // progress may have taken less).
  const std::uint64_t round = rounds_started_ + 1;
  flush_requested_ = true;
  wake_.notify_all();
  done_.wait(lk, [&] { return rounds_finished_ >= round || stopped_; });
  return committed_ >= ticket;
}

void StoreWriter::stop() {
  {
    std::lock_guard lk(mutex_);
    if (stopping_) {
      return;
    }
    stopping_ = true;
  }
  wake_.notify_all();
  thread_.join();
  // The thread is gone: this thread may use the connection now.
  const std::string checkpoint_error = checkpoint(SQLITE_CHECKPOINT_TRUNCATE);
  std::lock_guard lk(mutex_);
  stopped_ = true;
  if (!checkpoint_error.empty()) status_.last_error = checkpoint_error;
  if (!records_.empty() || !imu_.empty()) {
    status_.last_error = "at stop, " + std::to_string(records_.size()) + " records and " + std::to_string(imu_.size()) +
                         " IMU chunks could not be written: " + status_.last_error;
  }
  done_.notify_all();
}

StoreWriterStatus StoreWriter::status() const {
  std::lock_guard lk(mutex_);
  return status_;
}

void StoreWriter::run() {
  std::unique_lock lk(mutex_);
  auto next = std::chrono::steady_clock::now() + options_.commit_interval;
  for (;;) {
    wake_.wait_until(lk, next, [&] { return stopping_ || flush_requested_; });
    const bool final_round = stopping_;
    flush_requested_ = false;
    Batch batch{std::exchange(records_, {}), std::exchange(imu_, {}), submitted_};
    ++rounds_started_;
    status_.queued_records = 0;
    status_.queued_imu_chunks = 0;
    lk.unlock();

    Outcome out;
    std::string checkpoint_error;
    if (batch.records.empty() && batch.imu.empty()) {
      out.ok = true;
    } else {
      out = write(batch);
      if (out.ok) {
        ++commits_since_checkpoint_;
        const auto wal_bytes = static_cast<std::int64_t>(wal_frames_) * (page_size_bytes_ + kWalFrameHeaderBytes);
        if (out.session_ended)
          checkpoint_error = checkpoint(SQLITE_CHECKPOINT_TRUNCATE);
        else if (commits_since_checkpoint_ >= options_.checkpoint_every_commits ||
                 wal_bytes > options_.checkpoint_wal_bytes)
          checkpoint_error = checkpoint(SQLITE_CHECKPOINT_PASSIVE);
      }
    }

    lk.lock();
    rounds_finished_ = rounds_started_;
    status_.wal_bytes_written = wal_bytes_;
    if (out.ok) {
      committed_ = batch.ticket;
      if (!batch.records.empty() || !batch.imu.empty()) {
        ++status_.commits;
        status_.last_commit_s = out.commit_s;
      }
      status_.rows += out.rows;
      status_.rejected_rows += out.rejected;
      if (out.max_seq > status_.last_committed_seq) status_.last_committed_seq = out.max_seq;
      // The commit went through, but a checkpoint may still have found the disk full
      // (it grows the database file): report it, the frames stay safe in the WAL.
      status_.disk_full = checkpoint_disk_full_;
      status_.last_error = checkpoint_error.empty() ? out.rejection : checkpoint_error;
    } else {
      // Back to the head of the lanes, in order, ahead of what came meanwhile.
      records_.insert(records_.begin(), std::make_move_iterator(batch.records.begin()),
                      std::make_move_iterator(batch.records.end()));
      imu_.insert(imu_.begin(), std::make_move_iterator(batch.imu.begin()), std::make_move_iterator(batch.imu.end()));
      // Over the limit, the newest chunks go, as push_imu refuses the newest: what is kept
      // stays one contiguous run from the last commit on, and a replay sees one gap.
      while (imu_.size() > options_.imu_queue_limit) {
        imu_.pop_back();
        ++status_.dropped_imu_chunks;
      }
      status_.disk_full = out.disk_full;
      status_.last_error = out.error;
    }
    status_.queued_records = records_.size();
    status_.queued_imu_chunks = imu_.size();
    done_.notify_all();
    if (final_round) return;
    next = std::chrono::steady_clock::now() + (out.ok ? options_.commit_interval : options_.retry_interval);
  }
}

void StoreWriter::fail_batch(const DbError& e, Outcome& out) {
  sqlite3* h = db_.handle();
  const int primary = e.sqlite_code() & 0xff;
  out.ok = false;
  out.disk_full = primary == SQLITE_FULL || (primary == SQLITE_IOERR && sqlite3_system_errno(h) == ENOSPC);
  const int os_errno = sqlite3_system_errno(h);
  out.error = (out.disk_full ? std::string("disk full: ") : std::string()) + e.what() + " (SQLite code " +
              std::to_string(e.sqlite_code()) + (os_errno != 0 ? ", errno " + std::to_string(os_errno) : "") + ")";
  // SQLite may already have rolled back (https://sqlite.org/lang_transaction.html, "Response
  // To Errors Within A Transaction").
  if (sqlite3_get_autocommit(h) == 0) sqlite3_exec(h, "ROLLBACK", nullptr, nullptr, nullptr);
}

template <class Row>
bool StoreWriter::write_row(const Row& row, Outcome& out) {
  // A savepoint per row, so that a bad row is refused alone.
  db_.exec("SAVEPOINT row");
  try {
    if constexpr (std::is_same_v<Row, SessionStateChange>) {
      appender_.set_state(row.session_id, row.state, row.ended_utc);
      if (row.state == SessionState::stopped || row.state == SessionState::interrupted) out.session_ended = true;
    } else {
      appender_.append(row);
      if (row.seq > out.max_seq) out.max_seq = row.seq;
    }
    db_.exec("RELEASE row");
    ++out.rows;
    return true;
  } catch (const DbError& e) {
    if (!is_row_fault(e.sqlite_code())) {
      fail_batch(e, out);
      return false;
    }
    db_.exec("ROLLBACK TO row");
    db_.exec("RELEASE row");
    ++out.rejected;
    out.rejection = std::string("rejected a row: ") + e.what();
    return true;
  }
}

StoreWriter::Outcome StoreWriter::write(const Batch& batch) {
  Outcome out;
  try {
    db_.exec("BEGIN IMMEDIATE");
  } catch (const DbError& e) {
    fail_batch(e, out);
    return out;
  }
  try {
    for (const StoreRecord& r : batch.records) {
      const bool go_on = std::visit([&](const auto& row) { return write_row(row, out); }, r);
      if (!go_on) return out;
    }
    for (const StoredImuChunk& c : batch.imu) {
      if (!write_row(c, out)) return out;
    }
    const auto t0 = std::chrono::steady_clock::now();
    db_.exec("COMMIT");
    out.commit_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    out.ok = true;
  } catch (const DbError& e) {
    // SAVEPOINT/RELEASE/COMMIT themselves failed: the storage's fault.
    fail_batch(e, out);
  } catch (const std::exception& e) {
    // Out of memory and the like: keep the batch, retry later.
    fail_batch(DbError("database " + db_.path().string() + ": " + e.what(), SQLITE_NOMEM), out);
  }
  return out;
}

std::string StoreWriter::checkpoint(int mode) {
  int log_frames = 0;
  int checkpointed_frames = 0;
  const int rc = sqlite3_wal_checkpoint_v2(db_.handle(), nullptr, mode, &log_frames, &checkpointed_frames);
  commits_since_checkpoint_ = 0;
  checkpoint_disk_full_ = (rc & 0xff) == SQLITE_FULL;
  // A complete checkpoint lets the next commit restart the WAL from its beginning.
  if (rc == SQLITE_OK && log_frames == checkpointed_frames) wal_frames_ = 0;
  std::lock_guard lk(mutex_);
  if (rc == SQLITE_OK) {
    ++status_.checkpoints;
    return "";
  }
  // BUSY: a reader is on an older snapshot; the next checkpoint goes further.
  if ((rc & 0xff) == SQLITE_BUSY) return "";
  // Not fatal either: the frames stay in the WAL and the next checkpoint tries again.
  return "database " + db_.path().string() + ": checkpoint failed: " + sqlite3_errmsg(db_.handle());
}

}  // namespace physiod::db
