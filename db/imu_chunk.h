// The raw IMU chunk: one second of ICM-20948 samples exactly as the pipeline consumed
// them (raw register counts, the chip's full-scale codes and scale factors, ns timestamps),
// so that a replay of the stored session is bit-identical. Stored in imu_chunks.blob.
//
// Layout, format version 1, every field little-endian, no padding:
//
//   offset  size  field
//   0       4     magic "PIMU" (0x50 0x49 0x4D 0x55)
//   4       2     u16 format version (1)
//   6       4     u32 sample count N
//   10      1     u8 accel full-scale code (ACCEL_FS_SEL, 0..3 = +-2/4/8/16 g)
//   11      1     u8 gyro full-scale code (GYRO_FS_SEL, 0..3 = +-250/500/1000/2000 dps)
//   12      8     f64 accel scale, m/s^2 per count      (IEEE-754 binary64 bits, LE)
//   20      8     f64 gyro scale, rad/s per count
//   28      8     f64 mag scale, uT per count
//   36      8     f64 temperature scale, degC per count
//   44      8     f64 temperature offset, degC           (T = offset + scale * count)
//   52      N*37  samples, each:
//                   0   8  i64 t_ns (session clock, ns)
//                   8   8  u64 sequence (the driver's sample counter)
//                   16  6  i16 accel x, y, z (counts)
//                   22  6  i16 gyro x, y, z (counts)
//                   28  6  i16 mag x, y, z (counts, on the ICM-20948 axes: the driver turns the AK09916 counts)
//                   34  2  i16 temperature (counts)
//                   36  1  u8 flags: bit 0 mag fresh, bit 1 mag overflow; others zero
//
// The blob's length is exactly 52 + 37 N bytes. A new layout gets a new version number;
// decode() keeps reading every version it has ever written.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace physiod::db {

// One sample of the ICM-20948 in raw counts. The lead maps the driver's sample onto it.
struct RawImuSample {
  std::int64_t t_ns = 0;
  std::uint64_t sequence = 0;
  std::int16_t accel_counts[3] = {0, 0, 0};
  std::int16_t gyro_counts[3] = {0, 0, 0};
  std::int16_t mag_counts[3] = {0, 0, 0};
  std::int16_t temp_counts = 0;
  bool mag_fresh = false;     // the magnetometer sample is new in this read
  bool mag_overflow = false;  // AK09916 HOFL: the field exceeded the measuring range

  friend bool operator==(const RawImuSample&, const RawImuSample&) = default;
};

// The chip settings the counts were taken with.
struct ImuScale {
  std::uint8_t accel_fs_code = 0;
  std::uint8_t gyro_fs_code = 0;
  double accel_mps2_per_count = 0.0;
  double gyro_rad_s_per_count = 0.0;
  double mag_ut_per_count = 0.0;
  double temp_c_per_count = 0.0;
  double temp_offset_c = 0.0;

  friend bool operator==(const ImuScale&, const ImuScale&) = default;
};

struct ImuChunk {
  ImuScale scale;
  std::vector<RawImuSample> samples;

  friend bool operator==(const ImuChunk&, const ImuChunk&) = default;
};

class ImuChunkError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

inline constexpr std::uint16_t kImuChunkFormatVersion = 1;
inline constexpr std::size_t kImuChunkHeaderBytes = 52;
inline constexpr std::size_t kImuChunkSampleBytes = 37;
// A chunk holds one second; 1125 Hz nominal. The limit refuses a corrupt count before
// allocating: 16 s at the chip's fastest output rate (4.5 kHz gyro) is far above any chunk.
inline constexpr std::uint32_t kImuChunkMaxSamples = 16 * 4500;

// Encodes a chunk (format version 1). Throws ImuChunkError if it has more than
// kImuChunkMaxSamples samples or a full-scale code above 3.
std::vector<std::uint8_t> encode_imu_chunk(const ImuChunk& chunk);

// Decodes a blob written by encode_imu_chunk. Throws ImuChunkError naming what is wrong:
// wrong magic, unknown version, a length that does not match the count, unknown flag bits.
ImuChunk decode_imu_chunk(std::span<const std::uint8_t> blob);

}  // namespace physiod::db
