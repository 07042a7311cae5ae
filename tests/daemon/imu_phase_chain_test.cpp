// The chain physiod --simulate runs, in simulated time: the stair-session ankle
// (daemon/simulated_ankle.h) fed to the ICM-20948 register model, read by the real driver
// over the simulated bus at 102.27 Hz (16 g / 2000 dps full scale, so the phase detector
// sees the chip's quantisation and sampling, not the simulator's floating-point
// values), and the samples given to the stair phase detector (model/phase). The phase it
// reports must agree with the simulator's truth over the 8-minute cycle: at least 90 %
// of the time away from the true changes (the detector needs two strides, about 3 s, to
// confirm one; METHOD.md section 3), and every phase of the cycle must be found.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "daemon/simulated_ankle.h"
#include "model/phase/phase_detector.h"
#include "tests/support/simulated_imu.h"

namespace physiod::daemon {
namespace {

namespace imu = drivers::imu;
constexpr std::int64_t kMs = 1'000'000;

ExercisePhase at(const std::vector<phase::TruePhase>& truth, double t_s) {
  for (const phase::TruePhase& p : truth)
    if (t_s >= p.t_start_s && t_s < p.t_end_s) return p.phase;
  return truth.back().phase;
}

ExercisePhase at(const std::vector<phase::PhaseSegment>& track, double t_s) {
  for (const phase::PhaseSegment& p : track)
    if (t_s >= p.t_start_s && t_s < p.t_end_s) return p.phase;
  return track.back().phase;
}

TEST(ImuPhaseChain, DriverSamplesOfTheSimulatedAnkleGiveTheTruePhases) {
  const SimulatedAnkleMotion ankle = simulated_ankle_motion();
  ASSERT_TRUE(ankle.motion) << ankle.message;
  SimulatedAnkleCycle cycle;

  test::SimulatedImu chip(ankle.motion);
  for (std::int64_t now = 0; now < static_cast<std::int64_t>(cycle.period_s * 1000) * kMs; now += kMs) chip.step(now);
  ASSERT_EQ(chip.driver->state(), imu::Icm20948::State::streaming) << chip.driver->status_message();
  EXPECT_EQ(chip.driver->counters().transfer_errors, 0u);
  ASSERT_GT(chip.samples.size(), 48'000u);

  const phase::PhaseTrack track = chip.detect();
  ASSERT_TRUE(track.ok) << track.message;
  ASSERT_FALSE(track.segments.empty());

  // Time agreement on a 0.1 s grid, leaving out 4 s after each true change.
  int agree = 0, total = 0;
  bool seen[4] = {false, false, false, false};
  for (double t = 0.0; t < cycle.period_s; t += 0.1) {
    bool near_change = false;
    for (const phase::TruePhase& p : ankle.truth) near_change |= p.t_start_s > 0 && t >= p.t_start_s && t < p.t_start_s + 4.0;
    const ExercisePhase detected = at(track.segments, t);
    seen[static_cast<int>(detected)] = true;
    if (near_change) continue;
    ++total;
    agree += detected == at(ankle.truth, t);
  }
  const double agreement = static_cast<double>(agree) / total;
  std::printf("[ measured ] model -> driver (102.27 Hz) -> phase detector over one 480-s cycle: %zu samples, "
              "%ld strides, %zu phase changes, time agreement %.1f %% (%d of %d points)\n",
              chip.samples.size(), track.counters.strides, track.changes.size(), 100.0 * agreement, agree, total);
  EXPECT_GE(agreement, 0.90);
  EXPECT_TRUE(seen[static_cast<int>(ExercisePhase::rest)]);
  EXPECT_TRUE(seen[static_cast<int>(ExercisePhase::ascending)]);
  EXPECT_TRUE(seen[static_cast<int>(ExercisePhase::descending)]);
}

}  // namespace
}  // namespace physiod::daemon
