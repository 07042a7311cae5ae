// The raw IMU chunk layout: round trip, a golden chunk pinned byte by byte, refusals.
#include "db/imu_chunk.h"

#include <gtest/gtest.h>

#include <numbers>
#include <random>

namespace physiod::db {
namespace {

// The golden chunk's settings: +-8 g (4096 counts/g), +-2000 dps (16.4 counts/dps),
// AK09916 0.15 uT/count, ICM-20948 temperature 333.87 counts/degC around 21 degC.
ImuChunk golden_chunk() {
  ImuChunk c;
  c.scale = {2, 3, 9.80665 / 4096.0, std::numbers::pi / 180.0 / 16.4, 0.15, 1.0 / 333.87, 21.0};
  RawImuSample a;
  a.t_ns = 1'000'000'000;
  a.sequence = 7;
  a.accel_counts[0] = 1, a.accel_counts[1] = -2, a.accel_counts[2] = 4096;
  a.gyro_counts[0] = -32768, a.gyro_counts[1] = 32767, a.gyro_counts[2] = 0;
  a.mag_counts[0] = 100, a.mag_counts[1] = -100, a.mag_counts[2] = 5;
  a.temp_counts = 1234;
  a.mag_fresh = true;
  RawImuSample b;
  b.t_ns = 1'000'888'889;  // 1/1125 s later
  b.sequence = 8;
  b.accel_counts[2] = -4096;
  b.gyro_counts[0] = 1, b.gyro_counts[1] = 2, b.gyro_counts[2] = 3;
  b.temp_counts = -5;
  b.mag_overflow = true;
  c.samples = {a, b};
  return c;
}

// Written out independently of the encoder (Python's struct.pack('<...') of the layout in
// db/imu_chunk.h), so that the layout cannot change silently.
const std::vector<std::uint8_t> kGolden = {
    0x50, 0x49, 0x4d, 0x55, 0x01, 0x00, 0x02, 0x00, 0x00, 0x00, 0x02, 0x03,  //
    0x05, 0xa3, 0x92, 0x3a, 0x01, 0x9d, 0x63, 0x3f, 0x4b, 0xfd, 0xc0, 0x0e,  //
    0xaf, 0x6f, 0x51, 0x3f, 0x33, 0x33, 0x33, 0x33, 0x33, 0x33, 0xc3, 0x3f,  //
    0xb0, 0xbe, 0x51, 0xd1, 0x57, 0x89, 0x68, 0x3f, 0x00, 0x00, 0x00, 0x00,  //
    0x00, 0x00, 0x35, 0x40, 0x00, 0xca, 0x9a, 0x3b, 0x00, 0x00, 0x00, 0x00,  //
    0x07, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x01, 0x00, 0xfe, 0xff,  //
    0x00, 0x10, 0x00, 0x80, 0xff, 0x7f, 0x00, 0x00, 0x64, 0x00, 0x9c, 0xff,  //
    0x05, 0x00, 0xd2, 0x04, 0x01, 0x39, 0x5a, 0xa8, 0x3b, 0x00, 0x00, 0x00,  //
    0x00, 0x08, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  //
    0x00, 0x00, 0xf0, 0x01, 0x00, 0x02, 0x00, 0x03, 0x00, 0x00, 0x00, 0x00,  //
    0x00, 0x00, 0x00, 0xfb, 0xff, 0x02,
};

std::string decode_error(const std::vector<std::uint8_t>& blob) {
  try {
    decode_imu_chunk(blob);
  } catch (const ImuChunkError& e) {
    return e.what();
  }
  return "";
}

TEST(ImuChunk, GoldenChunkEncodesToThePinnedBytes) { EXPECT_EQ(encode_imu_chunk(golden_chunk()), kGolden); }

TEST(ImuChunk, GoldenBytesDecodeToTheChunk) { EXPECT_EQ(decode_imu_chunk(kGolden), golden_chunk()); }

TEST(ImuChunk, OneSecondAt1125HzRoundTripsBitForBit) {
  std::mt19937 rng(20261217);  // fixed seed: the test is reproducible
  std::uniform_int_distribution<int> counts(-32768, 32767);
  ImuChunk c = golden_chunk();
  c.samples.clear();
  for (int i = 0; i < 1125; ++i) {
    RawImuSample s;
    s.t_ns = 5'000'000'000 + i * 888'889;
    s.sequence = 1'000'000 + static_cast<std::uint64_t>(i);
    for (auto& v : s.accel_counts) v = static_cast<std::int16_t>(counts(rng));
    for (auto& v : s.gyro_counts) v = static_cast<std::int16_t>(counts(rng));
    for (auto& v : s.mag_counts) v = static_cast<std::int16_t>(counts(rng));
    s.temp_counts = static_cast<std::int16_t>(counts(rng));
    s.mag_fresh = i % 11 == 0;  // the magnetometer runs at 100 Hz
    s.mag_overflow = i % 97 == 0;
    c.samples.push_back(s);
  }
  const auto blob = encode_imu_chunk(c);
  EXPECT_EQ(blob.size(), kImuChunkHeaderBytes + 1125 * kImuChunkSampleBytes);
  EXPECT_EQ(decode_imu_chunk(blob), c);
}

TEST(ImuChunk, WrongMagicIsRefused) {
  auto blob = kGolden;
  blob[0] = 'X';
  EXPECT_NE(decode_error(blob).find("wrong magic"), std::string::npos) << decode_error(blob);
}

TEST(ImuChunk, UnknownVersionIsRefused) {
  auto blob = kGolden;
  blob[4] = 2;
  EXPECT_NE(decode_error(blob).find("format version 2 is unknown"), std::string::npos) << decode_error(blob);
}

TEST(ImuChunk, TruncatedOrOverlongBlobIsRefused) {
  auto shorter = kGolden;
  shorter.pop_back();
  EXPECT_NE(decode_error(shorter).find("must be 126 bytes, got 125"), std::string::npos) << decode_error(shorter);
  auto longer = kGolden;
  longer.push_back(0);
  EXPECT_NE(decode_error(longer).find("must be 126 bytes, got 127"), std::string::npos) << decode_error(longer);
  const std::vector<std::uint8_t> header_only(kGolden.begin(), kGolden.begin() + 10);
  EXPECT_NE(decode_error(header_only).find("shorter than its 52-byte header"), std::string::npos);
}

TEST(ImuChunk, ACountAboveTheLimitIsRefusedBeforeAllocating) {
  auto blob = kGolden;
  blob[6] = blob[7] = blob[8] = blob[9] = 0xff;
  EXPECT_NE(decode_error(blob).find("above the limit"), std::string::npos) << decode_error(blob);
}

TEST(ImuChunk, UnknownFlagBitsAreRefused) {
  auto blob = kGolden;
  blob.back() = 0x06;
  EXPECT_NE(decode_error(blob).find("unknown flag bits"), std::string::npos) << decode_error(blob);
}

TEST(ImuChunk, FullScaleCodeOutOfRangeIsRefusedBothWays) {
  ImuChunk c = golden_chunk();
  c.scale.gyro_fs_code = 4;
  EXPECT_THROW(encode_imu_chunk(c), ImuChunkError);
  auto blob = kGolden;
  blob[11] = 4;
  EXPECT_NE(decode_error(blob).find("full-scale code out of range"), std::string::npos) << decode_error(blob);
}

}  // namespace
}  // namespace physiod::db
