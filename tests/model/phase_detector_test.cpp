// The stair phase detector (model/phase/phase_detector.h) on simulated ankle sessions
// (model/phase/ankle_simulator.h) against their ground truth: stride classes (confusion
// counts), phase changes within two strides of the true change, standing, the height of a
// single stride, sample rates, and refused options and samples.
// Seeds: std::mt19937 seeds 20240611 (the simulator default), 7, 99 and 31337, stated at
// each use; the simulator's noise is realistic (accel 0.03 m/s^2, gyro 0.005 rad/s per
// sample, constant biases 0.05 m/s^2 and 0.005 rad/s) and the shank rotates ~30 degrees
// during every stance.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <vector>

#include "model/phase/ankle_simulator.h"
#include "model/phase/phase_detector.h"

namespace physiod::phase {
namespace {

PhaseDetectorOptions detector_options(double rate_hz) {
  PhaseDetectorOptions o;
  o.rate_hz = rate_hz;
  return o;
}

SimulatedSession simulate(const std::vector<SessionSegment>& script, std::uint32_t seed, double rate_hz = 200.0) {
  AnkleSimulatorOptions o;
  o.seed = seed;
  o.rate_hz = rate_hz;
  SimulatedSession s = simulate_ankle_session(script, o);
  EXPECT_TRUE(s.ok) << s.message;
  return s;
}

int index_of(StrideClass c) { return static_cast<int>(c); }  // level 0, ascent 1, descent 2

// Detected strides matched to true ones: the detected stride whose interval overlaps the
// true swing most (each used once).
struct Matching {
  std::array<std::array<int, 3>, 3> confusion{};  // [true][detected]
  int missed = 0, extra = 0, correct = 0, truth = 0;
  double max_level_dz_m = 0.0;
  std::vector<double> dz_error_m;  // detected - true, for matched strides
};

Matching match(const SimulatedSession& sim, const PhaseTrack& track) {
  Matching m;
  std::vector<bool> used(track.strides.size(), false);
  for (const TrueStride& t : sim.strides) {
    ++m.truth;
    int best = -1;
    double best_overlap = 0.0;
    for (std::size_t i = 0; i < track.strides.size(); ++i) {
      const StrideEvent& e = track.strides[i];
      const double overlap = std::min(e.t_end_s, t.t_end_s) - std::max(e.t_start_s, t.t_start_s);
      if (!used[i] && overlap > best_overlap) best = static_cast<int>(i), best_overlap = overlap;
    }
    if (best < 0) {
      ++m.missed;
      continue;
    }
    used[static_cast<std::size_t>(best)] = true;
    const StrideEvent& e = track.strides[static_cast<std::size_t>(best)];
    ++m.confusion[static_cast<std::size_t>(index_of(t.stride_class))][static_cast<std::size_t>(index_of(e.stride_class))];
    if (e.stride_class == t.stride_class) ++m.correct;
    m.dz_error_m.push_back(e.dz_m - t.dz_m);
    if (t.stride_class == StrideClass::level) m.max_level_dz_m = std::max(m.max_level_dz_m, std::abs(e.dz_m));
  }
  m.extra = static_cast<int>(std::count(used.begin(), used.end(), false));
  return m;
}

void print(const char* what, const Matching& m) {
  std::printf("[ measured ] %s: %d true strides, %d correct (%.2f %%), %d missed, %d extra\n", what, m.truth, m.correct,
              100.0 * m.correct / m.truth, m.missed, m.extra);
  std::printf("[ measured ]   confusion (rows true, columns detected: level ascent descent)\n");
  const char* names[] = {"level", "ascent", "descent"};
  for (int i = 0; i < 3; ++i)
    std::printf("[ measured ]   %-8s %4d %4d %4d\n", names[i], m.confusion[static_cast<std::size_t>(i)][0],
                m.confusion[static_cast<std::size_t>(i)][1], m.confusion[static_cast<std::size_t>(i)][2]);
  double sum = 0.0, sum2 = 0.0, worst = 0.0;
  for (double e : m.dz_error_m) sum += e, sum2 += e * e, worst = std::max(worst, std::abs(e));
  const double n = static_cast<double>(m.dz_error_m.size());
  std::printf("[ measured ]   dz error: mean %+.4f m, rms %.4f m, worst %.4f m; largest |dz| of a level stride %.4f m\n",
              sum / n, std::sqrt(sum2 / n), worst, m.max_level_dz_m);
}

TEST(AnkleSimulator, SessionIsConsistentAndTheAnkleRotatesInStance) {
  // Seed 20240611 (default). Standing: |accel| = g (bias aside), rate = bias; stance: the
  // shank rotates (an ankle, not a foot).
  const SimulatedSession s = simulate(stair_session_script(2, 5), 20240611);
  ASSERT_TRUE(s.ok);
  EXPECT_EQ(s.strides.size(), 10u + 5u + 2u + 5u + 5u + 2u + 5u + 10u);
  ASSERT_FALSE(s.samples.empty());
  EXPECT_NEAR(s.samples.size(), s.duration_s * 200.0, 2.0);
  const ImuSample& first = s.samples[100];  // standing, t = 0.5 s
  EXPECT_NEAR(first.accel_mps2.norm(), 9.80665, 0.15);
  EXPECT_LT(first.gyro_rads.norm(), 0.03);
  EXPECT_NEAR(first.field_uT.norm(), 50.0, 3.0);
  // Truth: stairs climb 2 x 17 cm per stride; phases are contiguous from 0 to the end.
  for (const TrueStride& t : s.strides) {
    const double want_m = t.stride_class == StrideClass::ascent ? 0.34 : t.stride_class == StrideClass::descent ? -0.34 : 0.0;
    EXPECT_NEAR(t.dz_m, want_m, 1e-12);
  }
  ASSERT_FALSE(s.phases.empty());
  EXPECT_EQ(s.phases.front().t_start_s, 0.0);
  EXPECT_EQ(s.phases.back().t_end_s, s.duration_s);
  for (std::size_t i = 1; i < s.phases.size(); ++i) EXPECT_EQ(s.phases[i].t_start_s, s.phases[i - 1].t_end_s);
  // Gyro norm in the middle of each stance (between the previous heel strike and toe-off).
  std::vector<double> stance_rates;
  for (std::size_t i = 1; i < s.strides.size(); ++i) {
    const double mid = 0.5 * (s.strides[i - 1].t_end_s + s.strides[i].t_start_s);
    stance_rates.push_back(s.samples[static_cast<std::size_t>(std::lround(mid * 200.0))].gyro_rads.norm());
  }
  std::sort(stance_rates.begin(), stance_rates.end());
  const double median = stance_rates[stance_rates.size() / 2];
  std::printf("[ measured ] mid-stance |gyro| median %.3f rad/s (ankle rotation over the planted foot)\n", median);
  EXPECT_GT(median, 0.5);
  EXPECT_LT(median, 1.6);
}

TEST(AnkleSimulator, RefusesBadScriptsAndOptions) {
  AnkleSimulatorOptions o;
  EXPECT_FALSE(simulate_ankle_session({}, o).ok);
  EXPECT_FALSE(simulate_ankle_session({{SegmentKind::stand, 0.0, 0}}, o).ok);
  EXPECT_FALSE(simulate_ankle_session({{SegmentKind::ascend, 0.0, 0}}, o).ok);
  o.rate_hz = 39.0;
  const SimulatedSession s = simulate_ankle_session({{SegmentKind::level, 0.0, 3}}, o);
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.message.find("rate_hz"), std::string::npos) << s.message;
}

TEST(PhaseDetector, StrideClassificationOnSimulatedStairSessions) {
  // Seeds 20240611, 7, 99: three sessions of 3 flights x 6 strides up and down with
  // landings, level walking and standing.
  Matching all;
  for (std::uint32_t seed : {20240611u, 7u, 99u}) {
    const SimulatedSession sim = simulate(stair_session_script(3, 6), seed);
    const PhaseTrack track = detect_phases(sim.samples, detector_options(200.0));
    ASSERT_TRUE(track.ok) << track.message;
    const Matching m = match(sim, track);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        all.confusion[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)] +=
            m.confusion[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
    all.missed += m.missed, all.extra += m.extra, all.correct += m.correct, all.truth += m.truth;
    all.max_level_dz_m = std::max(all.max_level_dz_m, m.max_level_dz_m);
    all.dz_error_m.insert(all.dz_error_m.end(), m.dz_error_m.begin(), m.dz_error_m.end());
  }
  print("200 Hz, seeds 20240611 7 99", all);
  EXPECT_GE(static_cast<double>(all.correct) / all.truth, 0.98);
  EXPECT_LE(all.extra, all.truth / 50);
  for (int c = 0; c < 3; ++c) EXPECT_GT(all.confusion[static_cast<std::size_t>(c)][static_cast<std::size_t>(c)], 20);
}

TEST(PhaseDetector, StrideClassificationAtOtherRates) {
  // Seed 31337 at 100 Hz and 1000 Hz: the window and durations are in seconds.
  for (double rate : {100.0, 1000.0}) {
    const SimulatedSession sim = simulate(stair_session_script(2, 6), 31337, rate);
    const PhaseTrack track = detect_phases(sim.samples, detector_options(rate));
    ASSERT_TRUE(track.ok) << track.message;
    const Matching m = match(sim, track);
    char what[64];
    std::snprintf(what, sizeof what, "%.0f Hz, seed 31337", rate);
    print(what, m);
    EXPECT_GE(static_cast<double>(m.correct) / m.truth, 0.98) << rate << " Hz";
  }
}

TEST(PhaseDetector, PhaseChangesWithinTwoStridesAndStanding) {
  // Seed 7. Every true change of phase must be reported, to the same phase, no later than
  // the stance that ends the second stride of the new phase (standing: standing_after_s
  // after the last stride, plus one window); and dated from within 0.5 s of the true start.
  // A stride is reported once its stance's stillest sample is known: at the end of that
  // stance or zupt_search_s into it, whichever comes first (issue 16: the zero-velocity
  // update at the stillest sample), so the deadline is the stride's end + zupt_search_s.
  const SimulatedSession sim = simulate(stair_session_script(3, 6), 7);
  const PhaseDetectorOptions o = detector_options(200.0);
  const PhaseTrack track = detect_phases(sim.samples, o);
  ASSERT_TRUE(track.ok) << track.message;
  int checked = 0, standing = 0;
  double worst_delay_s = 0.0, worst_dating_s = 0.0;
  for (std::size_t k = 1; k < sim.phases.size(); ++k) {
    const TruePhase& p = sim.phases[k];
    double deadline_s = 0.0;
    if (p.phase == ExercisePhase::rest) {
      deadline_s = p.t_start_s + o.standing_after_s + 0.2;
      ++standing;
    } else {
      // The second true stride that starts inside the new phase.
      int seen = 0;
      for (const TrueStride& t : sim.strides)
        if (t.t_start_s >= p.t_start_s && ++seen == 2) {
          deadline_s = t.t_end_s + o.zupt_search_s + 0.2;
          break;
        }
      ASSERT_EQ(seen, 2) << "a true phase of fewer than two strides at " << p.t_start_s;
    }
    const PhaseChange* found = nullptr;
    for (const PhaseChange& c : track.changes)
      if (c.to == p.phase && c.t_s >= p.t_start_s - 0.5 && c.t_s <= deadline_s) found = &c;
    ASSERT_NE(found, nullptr) << "no change to " << to_string(p.phase) << " for the true change at " << p.t_start_s
                              << " s (deadline " << deadline_s << " s)";
    worst_delay_s = std::max(worst_delay_s, found->t_s - p.t_start_s);
    worst_dating_s = std::max(worst_dating_s, std::abs(found->t_start_s - p.t_start_s));
    EXPECT_NEAR(found->t_start_s, p.t_start_s, 0.5) << to_string(p.phase);
    EXPECT_GT(found->confidence, 0.0);
    ++checked;
  }
  std::printf("[ measured ] %d true phase changes (%d to standing), %zu reported; worst report delay %.2f s, "
              "worst start dating error %.3f s\n",
              checked, standing, track.changes.size(), worst_delay_s, worst_dating_s);
  EXPECT_EQ(track.changes.size(), static_cast<std::size_t>(checked));
  EXPECT_GE(standing, 2);
  // The segments are contiguous and end standing.
  ASSERT_FALSE(track.segments.empty());
  EXPECT_EQ(track.segments.back().phase, ExercisePhase::rest);
  for (std::size_t i = 1; i < track.segments.size(); ++i)
    EXPECT_EQ(track.segments[i].t_start_s, track.segments[i - 1].t_end_s);
}

TEST(PhaseDetector, SingleStrideHeightByZuptIntegration) {
  // Seed 99: stand 3 s, one stride, stand 3 s; for an ascent, a descent and a level stride
  // the height change is recovered within 5 cm (METHOD.md's level band is +-5.5 cm) and the
  // length within 10 cm. It was 3 cm with the zero-velocity update at the first still
  // sample; at the stillest one the simulated ankle sensor still moves (the shank turns at
  // ~0.7 rad/s about the ankle, 8 cm below: ~6 cm/s), and that velocity, taken for drift,
  // costs ~2 cm until the lever-arm correction of issue 16 is in.
  for (SegmentKind kind : {SegmentKind::ascend, SegmentKind::descend, SegmentKind::level}) {
    const SimulatedSession sim = simulate({{SegmentKind::stand, 3.0, 0}, {kind, 0.0, 1}, {SegmentKind::stand, 3.0, 0}}, 99);
    const PhaseTrack track = detect_phases(sim.samples, detector_options(200.0));
    ASSERT_TRUE(track.ok);
    ASSERT_EQ(track.strides.size(), 1u);
    ASSERT_EQ(sim.strides.size(), 1u);
    const StrideEvent& e = track.strides[0];
    const TrueStride& t = sim.strides[0];
    std::printf("[ measured ] single %s stride: dz %.4f m (true %.2f), length %.3f m (true %.2f), "
                "times %.3f-%.3f s (true %.3f-%.3f)\n",
                std::string(to_string(t.stride_class)).c_str(), e.dz_m, t.dz_m, e.length_m, t.length_m, e.t_start_s,
                e.t_end_s, t.t_start_s, t.t_end_s);
    EXPECT_NEAR(e.dz_m, t.dz_m, 0.05);
    EXPECT_NEAR(e.length_m, t.length_m, 0.10);
    EXPECT_EQ(e.stride_class, t.stride_class);
    EXPECT_NEAR(e.t_start_s, t.t_start_s, 0.15);
    EXPECT_NEAR(e.t_end_s, t.t_end_s, 0.15);
    // One stride is not enough to leave standing (hysteresis of two strides).
    EXPECT_TRUE(track.changes.empty());
  }
}

TEST(PhaseDetector, SaturatedGyroscopeStridesAreFlaggedAndDiscarded) {
  // Seed 7. (1) A knock in the middle of one swing drives the gyroscope to its rail
  // (2000 dps, the default full scale) for 20 ms: that stride is flagged and discarded,
  // at most one more is lost (the spike also passes through the shank's gait-event
  // detector, which the simulated ankle switches to after 3 strides, as a false event),
  // and every stride kept is classed right. (2) A chip set to too small a range (2.5
  // rad/s, below the simulated swing's 3 rad/s peak) clips every swing: every stride is
  // discarded, none is given a class from a clipped rotation, and the phase stays rest.
  const SimulatedSession sim = simulate(stair_session_script(2, 6), 7);
  const PhaseDetectorOptions o = detector_options(200.0);
  const TrueStride& knocked = sim.strides[12];
  const double mid_s = 0.5 * (knocked.t_start_s + knocked.t_end_s);
  std::vector<ImuSample> knock = sim.samples;
  for (ImuSample& s : knock)
    if (std::abs(s.t_s - mid_s) <= 0.01) s.gyro_rads.x() = o.gyro_full_scale_rads;
  const PhaseTrack one = detect_phases(knock, o);
  ASSERT_TRUE(one.ok) << one.message;
  const Matching m = match(sim, one);
  std::printf("[ measured ] a 20 ms knock to the gyroscope's rail: %ld saturated samples, %ld stride(s) discarded "
              "for it; %d of %d true strides matched right, %d missed\n",
              one.counters.gyro_saturated_samples, one.counters.strides_saturated, m.correct, m.truth, m.missed);
  EXPECT_GE(one.counters.gyro_saturated_samples, 4);
  EXPECT_EQ(one.counters.strides_saturated, 1);
  EXPECT_GE(m.missed, 1);
  EXPECT_LE(m.missed, 2);
  EXPECT_EQ(m.correct, m.truth - m.missed);
  for (const StrideEvent& e : one.strides)
    EXPECT_FALSE(e.t_start_s < mid_s && e.t_end_s > mid_s) << "the knocked stride was kept";

  constexpr double kSmallRangeRads = 2.5;
  std::vector<ImuSample> clipped = sim.samples;
  for (ImuSample& s : clipped) s.gyro_rads = s.gyro_rads.cwiseMax(-kSmallRangeRads).cwiseMin(kSmallRangeRads);
  PhaseDetectorOptions small = o;
  small.gyro_full_scale_rads = kSmallRangeRads;
  const PhaseTrack all = detect_phases(clipped, small);
  ASSERT_TRUE(all.ok) << all.message;
  std::printf("[ measured ] every swing clipped at %.1f rad/s: %ld strides saturated and discarded, %zu kept "
              "(%zu true)\n",
              kSmallRangeRads, all.counters.strides_saturated, all.strides.size(), sim.strides.size());
  EXPECT_TRUE(all.strides.empty());
  EXPECT_GE(all.counters.strides_saturated, static_cast<long>(sim.strides.size()) - 2);
  for (const PhaseSegment& p : all.segments) EXPECT_EQ(p.phase, ExercisePhase::rest);
  // Unclipped, with the default full scale: nothing flagged.
  const PhaseTrack plain = detect_phases(sim.samples, o);
  EXPECT_EQ(plain.counters.gyro_saturated_samples, 0);
  EXPECT_EQ(plain.counters.strides_saturated, 0);
}

TEST(PhaseDetector, RefusesBadOptionsAndSamples) {
  PhaseDetectorOptions o;
  o.min_stance_s = 0.01;  // below the window
  auto c = PhaseDetector::create(o);
  EXPECT_FALSE(c.detector);
  EXPECT_NE(c.message.find("min_stance_s"), std::string::npos) << c.message;
  o = {};
  o.strides_to_change = 0;
  EXPECT_FALSE(PhaseDetector::create(o).detector);
  o = {};
  o.class_threshold_m = -0.1;
  EXPECT_FALSE(PhaseDetector::create(o).detector);
  // Below 40 Hz: refused with the reason (issue 16); 40 Hz itself is accepted.
  o = {};
  o.rate_hz = 39.9;
  c = PhaseDetector::create(o);
  EXPECT_FALSE(c.detector);
  EXPECT_NE(c.message.find("at least 40 Hz"), std::string::npos) << c.message;
  o.rate_hz = 40.0;
  EXPECT_TRUE(PhaseDetector::create(o).detector);

  auto d = PhaseDetector::create({});
  ASSERT_TRUE(d.detector);
  ImuSample s;
  s.t_s = 1.0;
  s.accel_mps2 = {0.0, 0.0, 9.80665};
  EXPECT_EQ(d.detector->feed(s).status, FeedStatus::used);
  EXPECT_EQ(d.detector->feed(s).status, FeedStatus::refused);  // same time
  s.t_s = 0.5;
  EXPECT_EQ(d.detector->feed(s).status, FeedStatus::refused);  // backwards
  s.t_s = 2.0;
  s.gyro_rads.x() = std::nan("");
  EXPECT_EQ(d.detector->feed(s).status, FeedStatus::refused);
  EXPECT_EQ(d.detector->counters().samples_refused, 3);
  EXPECT_EQ(d.detector->counters().samples_fed, 4);
  EXPECT_EQ(d.detector->phase(), ExercisePhase::rest);
}

}  // namespace
}  // namespace physiod::phase
