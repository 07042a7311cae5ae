// The raw IMU chunker and its inverse (imu_chunker.h).
#include "daemon/session/imu_chunker.h"

#include <stdexcept>
#include <utility>

namespace physiod::daemon::session {

namespace imu = drivers::imu;

db::ImuScale to_db_scale(const imu::ImuScale& s) {
  db::ImuScale d;
  d.accel_fs_code = s.accel_fs_code;
  d.gyro_fs_code = s.gyro_fs_code;
  d.accel_mps2_per_count = s.accel_mps2_per_count;
  d.gyro_rad_s_per_count = s.gyro_rps_per_count;
  d.mag_ut_per_count = s.mag_uT_per_count;
  d.temp_c_per_count = s.temp_c_per_count;
  d.temp_offset_c = s.temp_offset_c;
  return d;
}

imu::ImuScale from_db_scale(const db::ImuScale& d) {
  imu::ImuScale s;
  s.accel_fs_code = d.accel_fs_code;
  s.gyro_fs_code = d.gyro_fs_code;
  s.accel_mps2_per_count = d.accel_mps2_per_count;
  s.gyro_rps_per_count = d.gyro_rad_s_per_count;
  s.mag_uT_per_count = d.mag_ut_per_count;
  s.temp_c_per_count = d.temp_c_per_count;
  s.temp_offset_c = d.temp_offset_c;
  return s;
}

db::RawImuSample to_raw(const imu::ImuSample& s, std::int64_t t0_ns) {
  db::RawImuSample r;
  r.t_ns = s.t_ns - t0_ns;
  r.sequence = s.sequence;
  for (std::size_t i = 0; i < 3; ++i) {
    r.accel_counts[i] = s.counts.accel[i];
    r.gyro_counts[i] = s.counts.gyro[i];
    r.mag_counts[i] = s.counts.mag[i];
  }
  r.temp_counts = s.counts.temp;
  r.mag_fresh = s.mag_fresh;
  r.mag_overflow = s.mag_overflow;
  return r;
}

imu::ImuSample sample_from(const db::RawImuSample& r, const db::ImuScale& scale, std::int64_t t0_ns) {
  imu::ImuSample s;
  s.t_ns = r.t_ns + t0_ns;
  s.sequence = r.sequence;
  for (std::size_t i = 0; i < 3; ++i) {
    s.counts.accel[i] = r.accel_counts[i];
    s.counts.gyro[i] = r.gyro_counts[i];
    s.counts.mag[i] = r.mag_counts[i];
  }
  s.counts.temp = r.temp_counts;
  s.mag_fresh = r.mag_fresh;
  s.mag_overflow = r.mag_overflow;
  s.scale = from_db_scale(scale);
  imu::set_si_from_counts(s);
  return s;
}

db::StoredImuChunk stored_imu_chunk(const db::ImuChunk& chunk, std::int64_t session_id, std::int64_t seq) {
  db::StoredImuChunk row;
  row.session_id = session_id;
  row.seq = seq;
  row.t_s = chunk.samples.empty() ? 0.0 : static_cast<double>(chunk.samples.front().t_ns) / 1e9;
  row.format_version = db::kImuChunkFormatVersion;
  row.sample_count = static_cast<std::uint32_t>(chunk.samples.size());
  row.blob = db::encode_imu_chunk(chunk);
  return row;
}

ImuChunker::ImuChunker(std::int64_t t0_ns, std::int64_t chunk_ns) : t0_ns_(t0_ns), chunk_ns_(chunk_ns) {
  if (chunk_ns_ <= 0) throw std::invalid_argument("ImuChunker: chunk_ns must be positive");
}

std::int64_t ImuChunker::interval_of(std::int64_t t_ns) const {
  const std::int64_t rel = t_ns - t0_ns_;
  const std::int64_t q = rel / chunk_ns_;
  return (rel % chunk_ns_ < 0) ? q - 1 : q;  // floor, for samples before t0
}

std::optional<db::ImuChunk> ImuChunker::add(const imu::ImuSample& sample) {
  const std::int64_t interval = interval_of(sample.t_ns);
  const db::ImuScale scale = to_db_scale(sample.scale);
  std::optional<db::ImuChunk> closed;
  if (!open_.samples.empty() &&
      (interval != open_interval_ || scale != open_.scale || open_.samples.size() >= db::kImuChunkMaxSamples))
    closed = flush();
  if (open_.samples.empty()) {
    open_.scale = scale;
    open_interval_ = interval;
  }
  open_.samples.push_back(to_raw(sample, t0_ns_));
  return closed;
}

std::optional<db::ImuChunk> ImuChunker::flush() {
  if (open_.samples.empty()) return std::nullopt;
  std::optional<db::ImuChunk> out(std::move(open_));
  open_ = db::ImuChunk{};
  return out;
}

}  // namespace physiod::daemon::session
