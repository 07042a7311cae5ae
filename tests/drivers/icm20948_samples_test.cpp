// The ICM-20948 frame parser (drivers/imu/icm20948/icm20948_samples.h), table-driven on
// frames written out byte by byte from the register map (DS-000189: ACCEL_XOUT_H..TEMP_OUT_L
// big-endian at bank 0 0x2D..0x3A; then slave 0's AK09916 bytes ST1, HXL..HZH little-endian,
// TMPS, ST2, AK09916 section 9): counts, the magnetometer's y and z turned onto the ICM's
// axes, the status bits, and the scale of each full scale.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <vector>

#include "drivers/imu/icm20948/icm20948_samples.h"
#include "model/common/units.h"

namespace physiod::drivers::imu {
namespace {

struct FrameCase {
  const char* what;
  std::vector<std::uint8_t> bytes;
  ImuCounts counts;
  bool fresh, overrun, overflow;
};

TEST(Icm20948Frame, ParsesCountsAndStatusBits) {
  const std::vector<FrameCase> cases = {
      {"sensors only (no magnetometer)",
       {0x00, 0x01, 0xFF, 0xFF, 0x80, 0x00, 0x7F, 0xFF, 0x12, 0x34, 0xED, 0xCC, 0x01, 0x00},
       {{1, -1, -32768}, {32767, 0x1234, -0x1234}, {0, 0, 0}, 256},
       false, false, false},
      {"fresh measurement: HY and HZ negated onto the ICM's axes",
       {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0xFF, 0xF0,
        0x01, 0x96, 0x00, 0x32, 0x00, 0xCE, 0xFF, 0x00, 0x00},
       {{0, 0, 0}, {0, 0, 0}, {150, -50, 50}, -16},
       true, false, false},
      {"overrun and overflow; the extreme outputs +-32752 turn exactly, -32768 clamps",
       {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,
        0x03, 0xF0, 0x7F, 0x10, 0x80, 0x00, 0x80, 0x00, 0x08},
       {{0, 0, 0}, {0, 0, 0}, {32752, 32752, 32767}, 0},
       true, true, true},
  };
  for (const FrameCase& c : cases) {
    const Icm20948Frame f = parse_frame(c.bytes);
    EXPECT_EQ(f.counts, c.counts) << c.what;
    EXPECT_EQ(f.mag_fresh, c.fresh) << c.what;
    EXPECT_EQ(f.mag_overrun, c.overrun) << c.what;
    EXPECT_EQ(f.mag_overflow, c.overflow) << c.what;
  }
}

TEST(Icm20948Frame, ScaleOfEachFullScale) {
  // Datasheet sensitivities (DS-000189 tables 1 and 2) and the temperature's 333.87 LSB/degC, 21 degC.
  const double accel_lsb_per_g[4] = {16384.0, 8192.0, 4096.0, 2048.0};
  const double gyro_lsb_per_dps[4] = {131.0, 65.5, 32.8, 16.4};
  for (std::uint8_t fs = 0; fs < 4; ++fs) {
    const ImuScale s = sample_scale(static_cast<icm20948::AccelFs>(fs), static_cast<icm20948::GyroFs>(3 - fs));
    EXPECT_EQ(s.accel_fs_code, fs);
    EXPECT_EQ(s.gyro_fs_code, 3 - fs);
    EXPECT_EQ(s.accel_mps2_per_count, kStandardGravity_mps2 / accel_lsb_per_g[fs]);
    EXPECT_EQ(s.gyro_rps_per_count, kRadPerDeg / gyro_lsb_per_dps[3 - fs]);
    EXPECT_EQ(s.mag_uT_per_count, 0.15);
    EXPECT_EQ(s.temp_c_per_count, 1.0 / 333.87);
    EXPECT_EQ(s.temp_offset_c, 21.0);
  }
}

TEST(Icm20948Frame, MakeSampleComputesSiByToSi) {
  Icm20948Frame f;
  f.counts.accel = {2048, -2048, 1};
  f.counts.mag = {100, -100, 0};
  f.counts.temp = 334;
  f.mag_fresh = true;
  const ImuScale scale = sample_scale(icm20948::AccelFs::FS_16G, icm20948::GyroFs::FS_2000_DPS);
  const ImuSample s = make_sample(f, 123, 7, scale);
  EXPECT_EQ(s.t_ns, 123);
  EXPECT_EQ(s.sequence, 7u);
  EXPECT_EQ(s.counts, f.counts);
  EXPECT_EQ(s.scale, scale);
  EXPECT_TRUE(s.mag_fresh);
  EXPECT_FALSE(s.mag_overflow);
  EXPECT_EQ(s.accel_mps2.x(), kStandardGravity_mps2);  // 2048 counts at 16 g: one g (a power-of-two scale, exact)
  const ImuSi si = to_si(f.counts, scale);
  EXPECT_EQ(s.accel_mps2, si.accel_mps2);
  EXPECT_EQ(s.mag_uT, si.mag_uT);
  EXPECT_EQ(s.temp_c, si.temp_c);
}

}  // namespace
}  // namespace physiod::drivers::imu
