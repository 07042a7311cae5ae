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

struct Mount {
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
  const Mount mounts[] = {{"ankle 8 cm", {0.0, 0.04, 0.08}}, {"shank 25 cm", {0.0, 0.05, 0.25}}};
  std::uint32_t seed = 1601;
  for (const Mount& m : mounts) {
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

}  // namespace
}  // namespace physiod::phase
