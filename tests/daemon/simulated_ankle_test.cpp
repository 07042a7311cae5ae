// The ankle physiod --simulate feeds the ICM-20948 model (daemon/simulated_ankle.h): one
// 480-s cycle that repeats exactly, standing still for the first 120 s (|specific force|
// = g, no rotation), climbing from 120 s (the shank swings: gyro peaks over 2 rad/s, as
// the simulator's 3 rad/s mid-swing rate), still again in the last minute.
#include "daemon/simulated_ankle.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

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

// The closed-loop athlete's ankle is phase::AnkleStream fed one segment at a time: with
// no jitter and no sensor noise (the two draw differently in the stream) it must give the
// batch simulator's samples of the same script, stride for stride: the stitching adds no
// pause and no jump.
TEST(SimulatedAnkle, StreamedSegmentsGiveTheBatchSimulatorsMotion) {
  phase::AnkleSimulatorOptions o;
  o.jitter = 0.0;
  o.accel_noise_mps2 = o.gyro_noise_rads = o.field_noise_uT = 0.0;
  std::vector<phase::SessionSegment> script{{phase::SegmentKind::stand, 2.0, 0}};
  for (const phase::SegmentKind k : {phase::SegmentKind::ascend, phase::SegmentKind::turn,
                                     phase::SegmentKind::descend, phase::SegmentKind::ascend})
    for (int i = 0; i < 3; ++i) script.push_back({k, 0.0, 1});
  script.push_back({phase::SegmentKind::stand, 2.0, 0});
  const phase::SimulatedSession batch = phase::simulate_ankle_session(script, o);
  ASSERT_TRUE(batch.ok) << batch.message;

  phase::AnkleStream stream(o);
  std::size_t k = 0;
  double worst_accel = 0.0, worst_gyro = 0.0;
  phase::ImuSample s;
  for (const phase::SessionSegment& seg : script) {
    ASSERT_TRUE(stream.append(seg));
    for (; stream.next(s); ++k) {
      ASSERT_LT(k, batch.samples.size());
      EXPECT_DOUBLE_EQ(s.t_s, batch.samples[k].t_s);
      worst_accel = std::max(worst_accel, (s.accel_mps2 - batch.samples[k].accel_mps2).norm());
      worst_gyro = std::max(worst_gyro, (s.gyro_rads - batch.samples[k].gyro_rads).norm());
    }
  }
  EXPECT_GT(k, batch.samples.size() - 2 * static_cast<std::size_t>(o.rate_hz));  // all but the batch's closing stand
  EXPECT_LT(worst_accel, 1e-9);
  EXPECT_LT(worst_gyro, 1e-9);
  EXPECT_FALSE(stream.append({phase::SegmentKind::stand, 0.0, 0}));
  EXPECT_FALSE(stream.append({phase::SegmentKind::ascend, 0.0, 0}));
}

}  // namespace
}  // namespace physiod::daemon
