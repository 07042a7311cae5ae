// The raw IMU chunker (daemon/session/imu_chunker.h): 3.5 s of ICM-20948 samples at
// 1125 Hz, made by the register model and read by the real driver (FIFO mode) in
// simulated time, cut into chunks at whole seconds of the session clock, encoded and
// decoded as the store does (db/imu_chunk.h), and rebuilt with sample_from(): every
// member of every sample bit-identical to the driver's (doubles compared as their bits).
// Also: a scale change closes a chunk, samples before t0 go to their own interval, the
// store row of a chunk.
#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "daemon/session/imu_chunker.h"
#include "drivers/i2c/simulated_bus.h"
#include "drivers/imu/icm20948/icm20948.h"
#include "drivers/imu/icm20948/icm20948_model.h"
#include "drivers/imu/motion.h"
#include "model/common/units.h"

namespace physiod::daemon::session {
namespace {

namespace imu = drivers::imu;
constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kS = 1'000'000'000;

std::uint64_t bits(double x) { return std::bit_cast<std::uint64_t>(x); }

void expect_bit_identical(const imu::ImuSample& a, const imu::ImuSample& b) {
  EXPECT_EQ(a.t_ns, b.t_ns);
  EXPECT_EQ(a.sequence, b.sequence);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(bits(a.accel_mps2[i]), bits(b.accel_mps2[i])) << "accel " << i << " of sample " << a.sequence;
    EXPECT_EQ(bits(a.gyro_rps[i]), bits(b.gyro_rps[i])) << "gyro " << i << " of sample " << a.sequence;
    EXPECT_EQ(bits(a.mag_uT[i]), bits(b.mag_uT[i])) << "mag " << i << " of sample " << a.sequence;
  }
  EXPECT_EQ(bits(a.temp_c), bits(b.temp_c));
  EXPECT_EQ(a.mag_fresh, b.mag_fresh);
  EXPECT_EQ(a.mag_overflow, b.mag_overflow);
  EXPECT_EQ(a.counts, b.counts);
  EXPECT_EQ(a.scale, b.scale);
}

// The driver's samples of a tumbling chip at 1125 Hz: streaming first, then `duration`
// of samples.
std::vector<imu::ImuSample> driver_samples(std::int64_t duration_ns) {
  imu::Icm20948Model model(imu::slow_tumble(3.0));
  drivers::i2c::SimulatedBus bus;
  EXPECT_TRUE(bus.attach(imu::kIcm20948AddressAd0Low, model));
  imu::Icm20948Config config;
  config.rate_hz = 1125.0;
  imu::Icm20948 driver(bus, config);
  std::vector<drivers::gpio::Edge> edges;
  model.set_data_ready_callback([&edges](std::int64_t t) { edges.push_back({t}); });
  std::vector<imu::ImuSample> samples;
  std::int64_t now = 0;
  for (; now < 2 * kS && driver.state() != imu::Icm20948::State::streaming; now += kMs) {
    model.advance_to(now);
    driver.poll(now);
  }
  EXPECT_EQ(driver.state(), imu::Icm20948::State::streaming) << driver.status_message();
  edges.clear();
  for (const std::int64_t end = now + duration_ns; now < end; now += kMs) {
    model.advance_to(now);
    driver.poll(now);
    driver.on_data_ready(edges, 0, now, samples);
    edges.clear();
  }
  EXPECT_EQ(driver.counters().transfer_errors, 0u);
  return samples;
}

TEST(ImuChunker, DriverSamplesRoundTripBitIdenticalThroughTheStoreEncoding) {
  const std::vector<imu::ImuSample> all = driver_samples(3600 * kMs);
  ASSERT_GT(all.size(), 4000u);
  // The session starts 0.3 s after the first sample and lasts 3.5 s: chunks 0..3, the
  // last one half full; the samples before t0 form chunk -1.
  const std::int64_t t0 = all.front().t_ns + 300 * kMs;
  std::vector<imu::ImuSample> samples;
  for (const imu::ImuSample& s : all)
    if (s.t_ns - t0 < 3500 * kMs) samples.push_back(s);

  ImuChunker chunker(t0);
  std::vector<db::ImuChunk> chunks;
  for (const imu::ImuSample& s : samples)
    if (std::optional<db::ImuChunk> c = chunker.add(s)) chunks.push_back(std::move(*c));
  if (std::optional<db::ImuChunk> c = chunker.flush()) chunks.push_back(std::move(*c));
  EXPECT_EQ(chunker.pending(), 0u);
  EXPECT_FALSE(chunker.flush());
  ASSERT_EQ(chunks.size(), 5u);

  std::size_t total = 0;
  for (std::size_t k = 0; k < chunks.size(); ++k) {
    const std::int64_t second = static_cast<std::int64_t>(k) - 1;
    const db::ImuChunk& c = chunks[k];
    ASSERT_FALSE(c.samples.empty());
    // Every sample of the chunk in its session second, t_ns on the session clock.
    for (const db::RawImuSample& r : c.samples) {
      EXPECT_GE(r.t_ns, second * kS) << "chunk " << second;
      EXPECT_LT(r.t_ns, (second + 1) * kS) << "chunk " << second;
    }
    EXPECT_EQ(c.scale, to_db_scale(samples.front().scale));
    total += c.samples.size();
  }
  EXPECT_EQ(total, samples.size());
  // Full seconds hold the ODR's 1125 samples (1 s / 888.9 ns per sample, one either way
  // for where the second's edge falls between two samples).
  for (std::size_t k = 1; k <= 3; ++k) EXPECT_NEAR(static_cast<double>(chunks[k].samples.size()), 1125.0, 1.0);

  // Through the store's encoding and back.
  std::size_t i = 0;
  for (const db::ImuChunk& c : chunks) {
    const std::vector<std::uint8_t> blob = db::encode_imu_chunk(c);
    const db::ImuChunk back = db::decode_imu_chunk(blob);
    ASSERT_EQ(back, c);
    for (const db::RawImuSample& r : back.samples) expect_bit_identical(sample_from(r, back.scale, t0), samples[i++]);
  }
  EXPECT_EQ(i, samples.size());
  // Something moved: the counts are not all one value.
  EXPECT_NE(samples.front().counts, samples.back().counts);
}

imu::ImuScale scale_at(std::uint8_t accel_fs_code) {
  imu::ImuScale sc;
  sc.accel_fs_code = accel_fs_code;
  sc.gyro_fs_code = 3;
  // The ICM-20948's factors (16384 LSB/g at +-2 g, halved per code; 16.4 LSB/dps).
  sc.accel_mps2_per_count = kStandardGravity_mps2 / (16384.0 / (1 << accel_fs_code));
  sc.gyro_rps_per_count = kRadPerDeg / 16.4;
  sc.mag_uT_per_count = 0.15;
  sc.temp_c_per_count = 1.0 / 333.87;
  sc.temp_offset_c = 21.0;
  return sc;
}

imu::ImuSample synthetic(std::int64_t t_ns, std::uint64_t seq, const imu::ImuScale& scale) {
  imu::ImuSample s;
  s.t_ns = t_ns;
  s.sequence = seq;
  s.scale = scale;
  // Counts that vary from sample to sample, both signs, and the magnetometer's extreme.
  const int v = static_cast<int>(seq * 37 % 4000) - 2000;
  const auto c = static_cast<std::int16_t>(v);
  s.counts.accel = {c, static_cast<std::int16_t>(-v), 2048};
  s.counts.gyro = {static_cast<std::int16_t>(v / 3), 0, -1};
  s.counts.mag = {150, static_cast<std::int16_t>(-v), 32752};
  s.counts.temp = static_cast<std::int16_t>(3000 + v);
  s.mag_fresh = seq % 11 == 0;
  s.mag_overflow = seq % 22 == 0;
  imu::set_si_from_counts(s);
  return s;
}

TEST(ImuChunker, AScaleChangeClosesTheChunk) {
  const std::int64_t t0 = 5 * kS;
  ImuChunker chunker(t0);
  std::vector<imu::ImuSample> in;
  std::vector<db::ImuChunk> chunks;
  const auto add = [&](const imu::ImuSample& s) {
    in.push_back(s);
    if (std::optional<db::ImuChunk> c = chunker.add(s)) chunks.push_back(std::move(*c));
  };
  // Second 0: 10 samples at 16 g, then 5 at 2 g (a reconfiguration), then 16 g again.
  for (std::uint64_t k = 0; k < 10; ++k) add(synthetic(t0 + static_cast<std::int64_t>(k) * 10 * kMs, k, scale_at(3)));
  EXPECT_TRUE(chunks.empty());
  for (std::uint64_t k = 10; k < 15; ++k) add(synthetic(t0 + static_cast<std::int64_t>(k) * 10 * kMs, k, scale_at(0)));
  ASSERT_EQ(chunks.size(), 1u);
  EXPECT_EQ(chunks[0].samples.size(), 10u);
  EXPECT_EQ(chunks[0].scale.accel_fs_code, 3);
  add(synthetic(t0 + 150 * kMs, 15, scale_at(3)));
  ASSERT_EQ(chunks.size(), 2u);
  EXPECT_EQ(chunks[1].samples.size(), 5u);
  EXPECT_EQ(chunks[1].scale.accel_fs_code, 0);
  EXPECT_EQ(chunks[1].samples.front().t_ns, 100 * kMs);  // session clock
  // The last nanosecond of second 0 stays; the first of second 1 closes.
  add(synthetic(t0 + kS - 1, 16, scale_at(3)));
  EXPECT_EQ(chunks.size(), 2u);
  add(synthetic(t0 + kS, 17, scale_at(3)));
  ASSERT_EQ(chunks.size(), 3u);
  EXPECT_EQ(chunks[2].samples.size(), 2u);
  EXPECT_EQ(chunks[2].samples.back().t_ns, kS - 1);
  chunks.push_back(*chunker.flush());
  EXPECT_EQ(chunks[3].samples.size(), 1u);
  EXPECT_EQ(chunks[3].samples.front().t_ns, kS);

  std::size_t i = 0;
  for (const db::ImuChunk& c : chunks) {
    const db::ImuChunk back = db::decode_imu_chunk(db::encode_imu_chunk(c));
    for (const db::RawImuSample& r : back.samples) expect_bit_identical(sample_from(r, back.scale, t0), in[i++]);
  }
  EXPECT_EQ(i, in.size());
}

TEST(ImuChunker, SamplesBeforeT0FormTheirOwnInterval) {
  const std::int64_t t0 = 10 * kS;
  ImuChunker chunker(t0);
  EXPECT_FALSE(chunker.add(synthetic(t0 - 1, 0, scale_at(3))));
  std::optional<db::ImuChunk> c = chunker.add(synthetic(t0, 1, scale_at(3)));
  ASSERT_TRUE(c);
  ASSERT_EQ(c->samples.size(), 1u);
  EXPECT_EQ(c->samples.front().t_ns, -1);
  EXPECT_THROW(ImuChunker(t0, 0), std::invalid_argument);
}

TEST(ImuChunker, StoredRowCarriesTheEncodedChunk) {
  ImuChunker chunker(0);
  for (std::uint64_t k = 0; k < 3; ++k) chunker.add(synthetic(2 * kS + 500 * kMs + static_cast<std::int64_t>(k), k, scale_at(1)));
  const db::ImuChunk c = *chunker.flush();
  const db::StoredImuChunk row = stored_imu_chunk(c, 7, 42);
  EXPECT_EQ(row.session_id, 7);
  EXPECT_EQ(row.seq, 42);
  EXPECT_EQ(row.t_s, 2.5);
  EXPECT_EQ(row.sample_count, 3u);
  EXPECT_EQ(row.format_version, db::kImuChunkFormatVersion);
  EXPECT_EQ(row.blob.size(), db::kImuChunkHeaderBytes + 3 * db::kImuChunkSampleBytes);
  EXPECT_EQ(db::decode_imu_chunk(row.blob), c);
}

}  // namespace
}  // namespace physiod::daemon::session
