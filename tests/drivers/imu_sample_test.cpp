// to_si() (drivers/imu/imu_sample.h): counts times the scale's factor, the temperature's
// offset added, checked on values whose products are exact in binary64 (powers of two
// and small integers), so EXPECT_EQ is the claim.
#include <gtest/gtest.h>

#include <cstdint>
#include <limits>

#include "drivers/imu/imu_sample.h"

namespace physiod::drivers::imu {
namespace {

TEST(ToSi, MultipliesEachCountByItsFactor) {
  ImuScale sc;
  sc.accel_mps2_per_count = 0.5;
  sc.gyro_rps_per_count = 0.25;
  sc.mag_uT_per_count = 2.0;
  sc.temp_c_per_count = 0.125;
  sc.temp_offset_c = 21.0;
  ImuCounts c;
  c.accel = {2, -4, 32767};
  c.gyro = {-32768, 8, 0};
  c.mag = {3, -3, 100};
  c.temp = -16;
  const ImuSi si = to_si(c, sc);
  EXPECT_EQ(si.accel_mps2, Eigen::Vector3d(1.0, -2.0, 16383.5));
  EXPECT_EQ(si.gyro_rps, Eigen::Vector3d(-8192.0, 2.0, 0.0));
  EXPECT_EQ(si.mag_uT, Eigen::Vector3d(6.0, -6.0, 200.0));
  EXPECT_EQ(si.temp_c, 19.0);
}

TEST(ToSi, SetSiFromCountsWritesTheSampleMembers) {
  ImuSample s;
  s.scale.accel_mps2_per_count = 1.0;
  s.scale.gyro_rps_per_count = 1.0;
  s.scale.mag_uT_per_count = 1.0;
  s.scale.temp_c_per_count = 1.0;
  s.scale.temp_offset_c = 1.0;
  s.counts.accel = {1, 2, 3};
  s.counts.gyro = {4, 5, 6};
  s.counts.mag = {7, 8, 9};
  s.counts.temp = 10;
  set_si_from_counts(s);
  EXPECT_EQ(s.accel_mps2, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(s.gyro_rps, Eigen::Vector3d(4, 5, 6));
  EXPECT_EQ(s.mag_uT, Eigen::Vector3d(7, 8, 9));
  EXPECT_EQ(s.temp_c, 11.0);
}

}  // namespace
}  // namespace physiod::drivers::imu
