// Inserts of the session rows through statements prepared once: the writer thread's
// batches go through one Appender inside its own transaction (the Appender opens none).
// Each append also raises sessions.last_seq, so the last committed sequence number is
// committed atomically with the rows it counts.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "db/database.h"
#include "db/rows.h"

namespace physiod::db {

class Appender {
 public:
  explicit Appender(const Database& db);

  // Throws DbError (a flag containing a newline or empty, a seq already stored, an unknown
  // session, an IMU blob that does not decode or disagrees with its row (SQLITE_MISMATCH),
  // SQLITE_FULL, ...). The caller's transaction is left to roll back.
  void append(const StoredBreath& b);
  void append(const StoredEvent& e);
  void append(const StoredImuChunk& c);
  void append(const StoredSnapshot& s);
  void append(const StoredModel& m);
  void append(const StoredGrid& g);
  // Sets a session's state (ended_utc when given) in the same batch as its rows; a
  // finished session (stopped, interrupted) cannot change state (DbError, SQLITE_CONSTRAINT).
  void set_state(std::int64_t session_id, SessionState state, const std::optional<std::string>& ended_utc);
  // Raises sessions.last_seq to seq and last_t_s to t_s (never lowers either; a row with
  // no time of its own gives none) and stamps the commit's UTC, boot id and monotonic
  // clock (db/boot_clock.h).
  void raise_last_seq(std::int64_t session_id, std::int64_t seq, std::optional<double> t_s);

 private:
  const Database& db_;
  Statement breath_;
  Statement event_;
  Statement imu_;
  Statement snapshot_;
  Statement model_;
  Statement grid_;
  Statement state_;
  Statement last_seq_;
  const std::string boot_id_;  // read once: it changes only with a boot
};

// The named flags as stored: one per line.
std::string join_flags(const std::vector<std::string>& flags, const Database& db);
std::vector<std::string> split_flags(const std::string& text);

}  // namespace physiod::db
