// The stair phase detector (model/phase/phase_detector.h) on simulated sessions
// (model/phase/ankle_simulator.h) with the sensor strapped at different heights up the
// shank and turned about the leg, at 40, 100 and 1000 Hz (issue 16): at least 98 % of
// the strides classed right for each mount and rate.
// Seeds: std::mt19937 seeds 1601 + k for the k-th (mount, rate) case, for both the
// simulator's noise and jitter and the mount orientation drawn here: the sensor turned
// about the shank's long axis by U(-180, 180) degrees (any side of the leg), and tilted by
// U(-15, 15) degrees about the other two (a strap that is not straight).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "model/phase/ankle_simulator.h"
#include "model/phase/phase_detector.h"

namespace physiod::phase {
namespace {

struct MountCase {
  const char* name;
  Eigen::Vector3d offset_m;  // from the ankle joint, shank frame (z up the shank)
};

// Matched as in phase_detector_test.cpp: the detected stride overlapping each true swing most.
struct Score {
  int truth = 0, correct = 0, missed = 0, extra = 0;
  double dz_err_sum_m = 0.0, dz_err_max_m = 0.0;
};

Score score(const SimulatedSession& sim, const PhaseTrack& track) {
  Score sc;
  std::vector<bool> used(track.strides.size(), false);
  for (const TrueStride& t : sim.strides) {
    ++sc.truth;
    int best = -1;
    double best_overlap = 0.0;
    for (std::size_t i = 0; i < track.strides.size(); ++i) {
      const double overlap =
          std::min(track.strides[i].t_end_s, t.t_end_s) - std::max(track.strides[i].t_start_s, t.t_start_s);
      if (!used[i] && overlap > best_overlap) best = static_cast<int>(i), best_overlap = overlap;
    }
    if (best < 0) {
      ++sc.missed;
      continue;
    }
    used[static_cast<std::size_t>(best)] = true;
    const StrideEvent& e = track.strides[static_cast<std::size_t>(best)];
    sc.correct += e.stride_class == t.stride_class;
    sc.dz_err_sum_m += e.dz_m - t.dz_m;
    sc.dz_err_max_m = std::max(sc.dz_err_max_m, std::abs(e.dz_m - t.dz_m));
  }
  for (bool u : used) sc.extra += !u;
  return sc;
}

TEST(PhaseMount, StridesClassedRightForEachMountOrientationAndRate) {
  const MountCase mounts[] = {{"ankle 8 cm", {0.0, 0.04, 0.08}}, {"shank 25 cm", {0.0, 0.05, 0.25}}};
  std::uint32_t seed = 1601;
  for (const MountCase& m : mounts) {
    for (double rate : {40.0, 100.0, 1000.0}) {
      std::mt19937 rng(seed);
      std::uniform_real_distribution<double> about_leg(-180.0, 180.0), tilt(-15.0, 15.0);
      AnkleSimulatorOptions o;
      o.seed = seed;
      o.rate_hz = rate;
      o.sensor_offset_m = m.offset_m;
      o.mount_yaw_deg = about_leg(rng);
      o.mount_roll_deg = tilt(rng);
      o.mount_pitch_deg = tilt(rng);
      const SimulatedSession sim = simulate_ankle_session(stair_session_script(3, 6), o);
      ASSERT_TRUE(sim.ok) << sim.message;
      PhaseDetectorOptions d;
      d.rate_hz = rate;
      const PhaseTrack track = detect_phases(sim.samples, d);
      ASSERT_TRUE(track.ok) << track.message;
      const Score sc = score(sim, track);
      const double share = static_cast<double>(sc.correct) / sc.truth;
      std::printf("[ measured ] %s, %.0f Hz, seed %u (about the leg %+.0f deg, tilt %+.0f %+.0f deg): %d of %d "
                  "strides right (%.1f %%), %d missed, %d extra; dz error mean %+.3f m, worst %.3f m\n",
                  m.name, rate, seed, o.mount_yaw_deg, o.mount_roll_deg, o.mount_pitch_deg, sc.correct, sc.truth,
                  100.0 * share, sc.missed, sc.extra, sc.dz_err_sum_m / std::max(1, sc.truth - sc.missed),
                  sc.dz_err_max_m);
      EXPECT_GE(share, 0.98) << m.name << " at " << rate << " Hz, seed " << seed;
      EXPECT_LE(sc.extra, sc.truth / 50) << m.name << " at " << rate << " Hz";
      ++seed;
    }
  }
}

TEST(PhaseMount, ShankNeverStillIsSegmentedByItsGaitEvents) {
  // Seed 1701, shank 25 cm, 100 Hz: the shank turns 55 degrees over the stance (brisk
  // tibial progression, ~1.4 rad/s: above the stillness test's 1.1 rad/s, as on issue 16's
  // real shank recordings, where the lowest rate of a stride is 0.2-1.2 rad/s). The
  // stillness test (mount foot) misses most strides; the gait events of the sagittal rate
  // (mount shank) find them; automatic switches to the events once 4 swings found no
  // still stance, so only the strides before that are lost.
  AnkleSimulatorOptions o;
  o.seed = 1701;
  o.rate_hz = 100.0;
  o.sensor_offset_m = {0.0, 0.05, 0.25};
  o.stance_rotation_deg = 55.0;
  o.stance_pitch_start_deg = -20.0;
  const SimulatedSession sim = simulate_ankle_session(stair_session_script(3, 6), o);
  ASSERT_TRUE(sim.ok) << sim.message;
  for (Mount m : {Mount::foot, Mount::shank, Mount::automatic}) {
    PhaseDetectorOptions d;
    d.rate_hz = o.rate_hz;
    d.mount = m;
    const PhaseTrack track = detect_phases(sim.samples, d);
    ASSERT_TRUE(track.ok) << track.message;
    const Score sc = score(sim, track);
    std::printf("[ measured ] never-still shank, mount %s: %d of %d strides right (%.1f %%), %d missed, %d extra; "
                "mount at the end %s\n",
                std::string(to_string(m)).c_str(), sc.correct, sc.truth, 100.0 * sc.correct / sc.truth, sc.missed,
                sc.extra, std::string(to_string(track.mount)).c_str());
    if (m == Mount::foot) {
      EXPECT_LT(sc.correct, sc.truth / 2);
    }
    if (m == Mount::shank) {
      // 62 of 64 measured: the sensor 25 cm up a shank turning at 1.4 rad/s moves at
      // ~0.35 m/s at its stillest sample, which the zero-velocity update takes for drift
      // (the lever-arm correction of issue 16 is not in yet).
      EXPECT_GE(static_cast<double>(sc.correct) / sc.truth, 0.95);
    }
    if (m == Mount::automatic) {
      EXPECT_GE(sc.correct, sc.truth - 6);  // the swings before the switch, and the switch's stride
      EXPECT_EQ(track.mount, Mount::shank);
    }
  }
}

}  // namespace
}  // namespace physiod::phase
