// The ankle physiod --simulate feeds the ICM-20948 model (daemon/simulated_ankle.h): one
// 480-s cycle that repeats exactly, standing still for the first 120 s (|specific force|
// = g, no rotation), climbing from 120 s (the shank swings: gyro peaks over 2 rad/s, as
// the simulator's 3 rad/s mid-swing rate), still again in the last minute.
#include "daemon/simulated_ankle.h"

#include <gtest/gtest.h>

#include <algorithm>

namespace physiod::daemon {
namespace {

constexpr double kG = 9.80665;

double peak_rate(const drivers::imu::MotionTrajectory& m, double from_s, double to_s) {
  double peak = 0.0;
  for (double t = from_s; t < to_s; t += 0.005) peak = std::max(peak, m(t).angular_rate_rps.norm());
  return peak;
}

TEST(SimulatedAnkle, FollowsTheEightMinuteStairCycle) {
  const SimulatedAnkleMotion a = simulated_ankle_motion();
  ASSERT_TRUE(a.motion) << a.message;
  const drivers::imu::MotionTrajectory& m = a.motion;
  for (const double t : {10.0, 100.0, 130.0, 200.0, 330.0, 470.0}) {
    const drivers::imu::MotionState now = m(t), later = m(t + 480.0);
    EXPECT_EQ(now.specific_force_mps2, later.specific_force_mps2) << t;
    EXPECT_EQ(now.angular_rate_rps, later.angular_rate_rps) << t;
  }
  // Standing: gravity only (the simulator's noise and bias: tenths of m/s^2, mrad/s).
  for (double t = 5.0; t < 115.0; t += 7.3) {
    EXPECT_NEAR(m(t).specific_force_mps2.norm(), kG, 0.3) << t;
    EXPECT_LT(m(t).angular_rate_rps.norm(), 0.05) << t;
    EXPECT_NEAR(m(t).field_uT.norm(), 50.0, 3.0) << t;
  }
  EXPECT_LT(peak_rate(m, 5.0, 115.0), 0.05);
  EXPECT_GT(peak_rate(m, 125.0, 140.0), 2.0);   // climbing
  EXPECT_GT(peak_rate(m, 310.0, 330.0), 2.0);   // descending
  EXPECT_LT(peak_rate(m, 430.0, 479.0), 0.05);  // standing after the descent
}

}  // namespace
}  // namespace physiod::daemon
