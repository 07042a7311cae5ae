// Reading a session back (exports, replay) in short transactions of a few rows each, in
// seq order. A long read transaction pins the WAL: a checkpoint cannot go past the
// reader's snapshot, so the WAL grows for as long as it lasts
// (https://sqlite.org/wal.html#avoiding_excessively_large_wal_files). Each page of rows
// is read in its own transaction, resuming after the last seq seen (keyset paging), so the
// writer's checkpoints proceed between pages. Rows committed while a read goes on may
// appear at its end; none appears twice.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "db/database.h"
#include "db/rows.h"

namespace physiod::db {

// Rows per read transaction by default: 60 IMU chunks are one minute (~2.5 MB).
inline constexpr std::size_t kDefaultRowsPerRead = 60;

// One page: up to max_rows rows with seq > after_seq, in seq order, in one transaction.
std::vector<StoredBreath> read_breaths(const Database& db, std::int64_t session_id, std::int64_t after_seq,
                                       std::size_t max_rows);
std::vector<StoredEvent> read_events(const Database& db, std::int64_t session_id, std::int64_t after_seq,
                                     std::size_t max_rows);
std::vector<StoredImuChunk> read_imu_chunks(const Database& db, std::int64_t session_id, std::int64_t after_seq,
                                            std::size_t max_rows);
std::vector<StoredSnapshot> read_snapshots(const Database& db, std::int64_t session_id, std::int64_t after_seq,
                                           std::size_t max_rows);
std::vector<StoredModel> read_models(const Database& db, std::int64_t session_id, std::int64_t after_seq,
                                     std::size_t max_rows);

// The session's newest live snapshot of an output, if any (one row read, by the seq index).
std::optional<StoredSnapshot> read_latest_snapshot(const Database& db, std::int64_t session_id, ModelOutput output);

// The session's identification grid (stored at its end), if any.
std::optional<StoredGrid> read_grid(const Database& db, std::int64_t session_id);

// Every row of the session, page by page (rows_per_read rows per transaction, at least 1);
// fn runs between transactions, so it may write or checkpoint on another connection.
void for_each_breath(const Database& db, std::int64_t session_id, const std::function<void(const StoredBreath&)>& fn,
                     std::size_t rows_per_read = kDefaultRowsPerRead);
void for_each_event(const Database& db, std::int64_t session_id, const std::function<void(const StoredEvent&)>& fn,
                    std::size_t rows_per_read = kDefaultRowsPerRead);
void for_each_imu_chunk(const Database& db, std::int64_t session_id,
                        const std::function<void(const StoredImuChunk&)>& fn,
                        std::size_t rows_per_read = kDefaultRowsPerRead);
void for_each_snapshot(const Database& db, std::int64_t session_id,
                       const std::function<void(const StoredSnapshot&)>& fn,
                       std::size_t rows_per_read = kDefaultRowsPerRead);
void for_each_model(const Database& db, std::int64_t session_id, const std::function<void(const StoredModel&)>& fn,
                    std::size_t rows_per_read = kDefaultRowsPerRead);

}  // namespace physiod::db
