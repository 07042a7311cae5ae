// The raw IMU of a session cut into the store's chunks (db/imu_chunk.h): the driver's
// samples, as the pipeline consumed them, grouped by whole seconds of the session clock
// (t_ns - t0_ns) into db::ImuChunk (raw counts, one scale, t_ns on the session clock),
// and the inverse a replay runs: a stored sample back into the driver's sample, its SI
// values recomputed by drivers::imu::to_si, so they are bit-identical to the originals.
// Single-threaded (the pipeline's thread); no I/O.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>

#include "db/imu_chunk.h"
#include "db/rows.h"
#include "drivers/imu/imu_sample.h"

namespace physiod::daemon::session {

inline constexpr std::int64_t kImuChunk_ns = 1'000'000'000;  // one row per second (issue 14)

// The scale in the store's terms and back (the same seven numbers).
db::ImuScale to_db_scale(const drivers::imu::ImuScale& scale);
drivers::imu::ImuScale from_db_scale(const db::ImuScale& scale);

// A driver sample as stored: counts, flags, sequence, t_ns - t0_ns.
db::RawImuSample to_raw(const drivers::imu::ImuSample& sample, std::int64_t t0_ns);
// The driver's sample a stored one was made from (t_ns + t0_ns, SI by to_si): equal to
// the original in every member.
drivers::imu::ImuSample sample_from(const db::RawImuSample& raw, const db::ImuScale& scale, std::int64_t t0_ns);

// A chunk as a row of the store: its blob (encode_imu_chunk), the first sample's session
// time in seconds, the count and format version. Throws db::ImuChunkError as encode does.
db::StoredImuChunk stored_imu_chunk(const db::ImuChunk& chunk, std::int64_t session_id, std::int64_t seq);

// Groups samples into chunks. A chunk holds the samples of one chunk_ns interval of the
// session clock, [k * chunk_ns, (k + 1) * chunk_ns), and one scale: add() closes the open
// chunk and returns it when a sample falls in another interval, when the scale changes
// (a reconfiguration at other full scales), or when it holds db::kImuChunkMaxSamples.
// Samples keep the order they were added in; a sample before t0 lands in a negative
// interval (floor division), not in the first one.
class ImuChunker {
 public:
  // Throws std::invalid_argument unless chunk_ns > 0.
  explicit ImuChunker(std::int64_t t0_ns, std::int64_t chunk_ns = kImuChunk_ns);

  // Adds a sample; returns the chunk it closed, if it closed one.
  std::optional<db::ImuChunk> add(const drivers::imu::ImuSample& sample);
  // Returns the open chunk (and forgets it), if it has samples: the session's end.
  std::optional<db::ImuChunk> flush();

  std::int64_t t0_ns() const { return t0_ns_; }
  std::size_t pending() const { return open_.samples.size(); }  // samples in the open chunk

 private:
  std::int64_t interval_of(std::int64_t t_ns) const;

  std::int64_t t0_ns_;
  std::int64_t chunk_ns_;
  db::ImuChunk open_;
  std::int64_t open_interval_ = 0;  // meaningful while open_ has samples
};

}  // namespace physiod::daemon::session
