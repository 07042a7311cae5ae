// Encoding and decoding of raw IMU chunks, byte by byte in little-endian order (no struct
// memcpy: the layout must not depend on the compiler's padding or the host's byte order).
#include "db/imu_chunk.h"

#include <bit>
#include <string>

namespace physiod::db {
namespace {

constexpr std::uint8_t kMagic[4] = {'P', 'I', 'M', 'U'};
constexpr std::uint8_t kFlagMagFresh = 0x01;
constexpr std::uint8_t kFlagMagOverflow = 0x02;
constexpr std::uint8_t kKnownFlags = kFlagMagFresh | kFlagMagOverflow;
constexpr std::uint8_t kMaxFullScaleCode = 3;  // FS_SEL is a two-bit field on the ICM-20948

class Writer {
 public:
  explicit Writer(std::vector<std::uint8_t>& out) : out_(out) {}
  void u8(std::uint8_t v) { out_.push_back(v); }
  void u16(std::uint16_t v) { put(v, 2); }
  void u32(std::uint32_t v) { put(v, 4); }
  void u64(std::uint64_t v) { put(v, 8); }
  void i16(std::int16_t v) { u16(static_cast<std::uint16_t>(v)); }
  void i64(std::int64_t v) { u64(static_cast<std::uint64_t>(v)); }
  void f64(double v) { u64(std::bit_cast<std::uint64_t>(v)); }

 private:
  void put(std::uint64_t v, int bytes) {
    for (int i = 0; i < bytes; ++i) out_.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  std::vector<std::uint8_t>& out_;
};

class Reader {
 public:
  explicit Reader(std::span<const std::uint8_t> in) : in_(in) {}
  std::uint8_t u8() { return in_[pos_++]; }
  std::uint16_t u16() { return static_cast<std::uint16_t>(get(2)); }
  std::uint32_t u32() { return static_cast<std::uint32_t>(get(4)); }
  std::uint64_t u64() { return get(8); }
  std::int16_t i16() { return static_cast<std::int16_t>(u16()); }
  std::int64_t i64() { return static_cast<std::int64_t>(u64()); }
  double f64() { return std::bit_cast<double>(u64()); }

 private:
  std::uint64_t get(int bytes) {
    std::uint64_t v = 0;
    for (int i = 0; i < bytes; ++i) v |= std::uint64_t{in_[pos_++]} << (8 * i);
    return v;
  }
  std::span<const std::uint8_t> in_;
  std::size_t pos_ = 0;
};

}  // namespace

std::vector<std::uint8_t> encode_imu_chunk(const ImuChunk& chunk) {
  if (chunk.samples.size() > kImuChunkMaxSamples)
    throw ImuChunkError("IMU chunk of " + std::to_string(chunk.samples.size()) + " samples exceeds the limit of " +
                        std::to_string(kImuChunkMaxSamples));
  if (chunk.scale.accel_fs_code > kMaxFullScaleCode || chunk.scale.gyro_fs_code > kMaxFullScaleCode)
    throw ImuChunkError("IMU chunk full-scale code out of range (accel " + std::to_string(chunk.scale.accel_fs_code) +
                        ", gyro " + std::to_string(chunk.scale.gyro_fs_code) + "; 0..3)");
  std::vector<std::uint8_t> out;
  out.reserve(kImuChunkHeaderBytes + kImuChunkSampleBytes * chunk.samples.size());
  Writer w(out);
  for (const std::uint8_t m : kMagic) w.u8(m);
  w.u16(kImuChunkFormatVersion);
  w.u32(static_cast<std::uint32_t>(chunk.samples.size()));
  w.u8(chunk.scale.accel_fs_code);
  w.u8(chunk.scale.gyro_fs_code);
  w.f64(chunk.scale.accel_mps2_per_count);
  w.f64(chunk.scale.gyro_rad_s_per_count);
  w.f64(chunk.scale.mag_ut_per_count);
  w.f64(chunk.scale.temp_c_per_count);
  w.f64(chunk.scale.temp_offset_c);
  for (const RawImuSample& s : chunk.samples) {
    w.i64(s.t_ns);
    w.u64(s.sequence);
    for (const std::int16_t v : s.accel_counts) w.i16(v);
    for (const std::int16_t v : s.gyro_counts) w.i16(v);
    for (const std::int16_t v : s.mag_counts) w.i16(v);
    w.i16(s.temp_counts);
    w.u8(static_cast<std::uint8_t>((s.mag_fresh ? kFlagMagFresh : 0) | (s.mag_overflow ? kFlagMagOverflow : 0)));
  }
  return out;
}

ImuChunk decode_imu_chunk(std::span<const std::uint8_t> blob) {
  if (blob.size() < kImuChunkHeaderBytes)
    throw ImuChunkError("IMU chunk of " + std::to_string(blob.size()) + " bytes is shorter than its " +
                        std::to_string(kImuChunkHeaderBytes) + "-byte header");
  Reader r(blob);
  for (const std::uint8_t m : kMagic) {
    if (r.u8() != m) throw ImuChunkError("IMU chunk has a wrong magic (expected \"PIMU\")");
  }
  const std::uint16_t version = r.u16();
  if (version != kImuChunkFormatVersion)
    throw ImuChunkError("IMU chunk format version " + std::to_string(version) + " is unknown (this build reads " +
                        std::to_string(kImuChunkFormatVersion) + ")");
  const std::uint32_t count = r.u32();
  if (count > kImuChunkMaxSamples)
    throw ImuChunkError("IMU chunk claims " + std::to_string(count) + " samples, above the limit of " +
                        std::to_string(kImuChunkMaxSamples));
  const std::size_t expected = kImuChunkHeaderBytes + kImuChunkSampleBytes * count;
  if (blob.size() != expected)
    throw ImuChunkError("IMU chunk of " + std::to_string(count) + " samples must be " + std::to_string(expected) +
                        " bytes, got " + std::to_string(blob.size()));
  ImuChunk chunk;
  chunk.scale.accel_fs_code = r.u8();
  chunk.scale.gyro_fs_code = r.u8();
  if (chunk.scale.accel_fs_code > kMaxFullScaleCode || chunk.scale.gyro_fs_code > kMaxFullScaleCode)
    throw ImuChunkError("IMU chunk full-scale code out of range (accel " + std::to_string(chunk.scale.accel_fs_code) +
                        ", gyro " + std::to_string(chunk.scale.gyro_fs_code) + "; 0..3)");
  chunk.scale.accel_mps2_per_count = r.f64();
  chunk.scale.gyro_rad_s_per_count = r.f64();
  chunk.scale.mag_ut_per_count = r.f64();
  chunk.scale.temp_c_per_count = r.f64();
  chunk.scale.temp_offset_c = r.f64();
  chunk.samples.resize(count);
  for (std::uint32_t i = 0; i < count; ++i) {
    RawImuSample& s = chunk.samples[i];
    s.t_ns = r.i64();
    s.sequence = r.u64();
    for (std::int16_t& v : s.accel_counts) v = r.i16();
    for (std::int16_t& v : s.gyro_counts) v = r.i16();
    for (std::int16_t& v : s.mag_counts) v = r.i16();
    s.temp_counts = r.i16();
    const std::uint8_t flags = r.u8();
    if ((flags & ~kKnownFlags) != 0)
      throw ImuChunkError("IMU chunk sample " + std::to_string(i) + " has unknown flag bits (flags byte " +
                          std::to_string(flags) + "; only bits 0 and 1 are defined)");
    s.mag_fresh = (flags & kFlagMagFresh) != 0;
    s.mag_overflow = (flags & kFlagMagOverflow) != 0;
  }
  return chunk;
}

}  // namespace physiod::db
