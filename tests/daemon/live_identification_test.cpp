// The session's live identification (daemon/session/live_identification.h) against the
// virtual athlete's known truth (model/kinetics/virtual_athlete.h, seed documented per
// test): over a 12-minute stair session of alternating ascents and descents, the live
// VO2 model's gain and time index at the end are those of the athlete's own descent-to-
// ascent step, its first estimate comes before minute 5, outliers (the athlete's coughs
// and swallowed breaths) are judged and kept out, and the input code 3 never enters.
#include "daemon/session/live_identification.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "model/common/units.h"
#include "model/kinetics/virtual_athlete.h"
#include "tests/support/sanitizers.h"

namespace physiod::daemon::session {
namespace {

// The virtual athlete's constants (virtual_athlete.h): 1 MET = 3.5 ml/kg/min; ascent 8.8
// MET, descent 3.5 MET; VO2 TD 15 s, tau 30 s.
constexpr double kMlPerKgMinPerMet = 3.5, kAscentMet = 8.8, kDescentMet = 3.5, kTd_s = 15.0, kTau_s = 30.0;
constexpr double kProtocolEnd_s = 720.0, kSessionEnd_s = 840.0;

// Rest 90 s, then ascents of 70 s (a 10-s landing in the middle, level) and descents of
// 50 s until 720 s: bouts of about the length the protocol's zone makes them (the closed-
// loop session of session_run_test.cpp: 9 cues in the 570 s after the rest), then the
// recovery at rest to 840 s (ProtocolOptions::recovery_s, 2 min). The detector's phase:
ExercisePhase scripted(double t_s) {
  if (t_s < 90.0 || t_s >= kProtocolEnd_s) return ExercisePhase::rest;
  const double in_period = std::fmod(t_s - 90.0, 120.0);
  if (in_period < 70.0) return in_period >= 30.0 && in_period < 40.0 ? ExercisePhase::level : ExercisePhase::ascending;
  return ExercisePhase::descending;
}
// The athlete's bout: a landing inside a climb is part of the climb, for its metabolism
// as for the model's input (identification_input(); the simulated athlete of the session
// tests does the same, daemon/simulated_athlete.h Activity).
ExercisePhase bout(double t_s) {
  const ExercisePhase p = scripted(t_s);
  return p == ExercisePhase::level ? ExercisePhase::ascending : p;
}

struct SessionRun {
  std::vector<LiveSnapshot> snapshots;
  int breaths = 0, outliers = 0;
};

// Run to end_s (the whole session by default; shorter under the sanitizers where a test's
// point does not need the recovery).
SessionRun run_session(const LiveIdentificationOptions& options, std::uint32_t seed, double end_s = kSessionEnd_s) {
  kinetics::AthleteOptions ao;
  ao.seed = seed;
  kinetics::VirtualAthlete athlete(ao);
  LiveIdentificationCreated c = LiveIdentification::create(options);
  EXPECT_TRUE(c.identification) << c.message;
  SessionRun r;
  if (!c.identification) return r;
  LiveIdentification& live = *c.identification;
  ExercisePhase phase = ExercisePhase::rest;
  for (double t = 0.5; t <= end_s; t += 0.5) {
    if (scripted(t) != phase) {
      phase = scripted(t);
      live.phase(t, phase);
    }
    for (const signal::BreathRecord& b : athlete.advance_to(t, bout(t))) {
      ++r.breaths;
      if (live.breath(b.t_s, b, r.snapshots).outlier()) ++r.outliers;
    }
  }
  return r;
}

const LiveIdentificationOptions kDefaults{};

const LiveSnapshot* last_of(const SessionRun& r, LiveOutput o) {
  for (auto it = r.snapshots.rbegin(); it != r.snapshots.rend(); ++it)
    if (it->output == o) return &*it;
  return nullptr;
}

// The criterion: the live VO2 model at the session's end (after the recovery) has
// its gain within 10 % and its time index within 15 % of the athlete's descent-to-ascent
// step (in ml/min per input unit: 1298.5; 56.6 s). Seeds 11 to 16 (11 alone under the
// sanitizers, for time). The live default is the input map baseline_offset without
// forgetting (live_identification.h says why); printed beside it for the first seed, the
// linear class the session used before (constant offset, W = 400): -41 % to -39 % on
// seeds 11 to 16, the compromise of the rest-to-descent and descent-to-ascent slopes
// (live.h, Input map).
TEST(LiveIdentification, TheLiveVo2ModelEndsAtTheAthletesOwnStep) {
  // The descent-to-ascent step of one input unit (code 1 -> 2): (8.8 - 3.5) MET.
  const double gain = (kAscentMet - kDescentMet) * kMlPerKgMinPerMet * 70.0;
  // The mono-exponential with delay reaches 75 % at TD + tau ln 4.
  const double time_index = kTd_s + kTau_s * std::log(4.0);
  // The athlete's rest on the code axis of descent (1) and ascent (2): 1 - (3.5 - 1.3) / (8.8 - 3.5).
  const double rest_on_the_line = 1.0 - (kDescentMet - 1.3) / (kAscentMet - kDescentMet);
  LiveIdentificationOptions linear;
  linear.fir.offset = identification::OffsetMode::constant;
  linear.fir.input_map = identification::InputMap::linear;
  linear.fir.window_samples = 400.0;
  const std::vector<std::uint32_t> seeds =
      test::kSanitized ? std::vector<std::uint32_t>{11u} : std::vector<std::uint32_t>{11u, 12u, 13u, 14u, 15u, 16u};
  for (std::uint32_t seed : seeds) {
    const LiveIdentificationOptions* const classes[] = {&kDefaults, &linear};
    for (const LiveIdentificationOptions* o : classes) {
      // The comparison, once (not under the sanitizers, for time).
      if (o == &linear && (seed != seeds.front() || test::kSanitized)) continue;
      const SessionRun r = run_session(*o, seed);
      const LiveSnapshot* vo2 = last_of(r, LiveOutput::vo2);
      ASSERT_NE(vo2, nullptr) << "seed " << seed;
      std::printf("[ measured ] seed %u, input map %s, offset %s, W %.0f: live VO2 at %.0f s: gain %.1f ml/min per unit "
                  "(athlete %.1f, %+.1f %%), time index %.1f s (%.1f, %+.1f %%), input offset %.3f (athlete %.3f)\n",
                  seed, std::string(identification::to_string(o->fir.input_map)).c_str(),
                  std::string(identification::to_string(vo2->model.offset)).c_str(), o->fir.window_samples, vo2->t_s,
                  vo2->model.gain, gain, 100.0 * (vo2->model.gain / gain - 1.0), vo2->model.time_index_s, time_index,
                  100.0 * (vo2->model.time_index_s / time_index - 1.0), vo2->model.input_offset, rest_on_the_line);
      if (o != &kDefaults) continue;
      EXPECT_GT(vo2->t_s, kSessionEnd_s - 10.0) << "the last snapshot comes at the session's end";
      EXPECT_NEAR(vo2->model.gain, gain, 0.10 * gain) << "seed " << seed;
      EXPECT_NEAR(vo2->model.time_index_s, time_index, 0.15 * time_index) << "seed " << seed;
      // The map's offset is the athlete's rest on the exercise levels' line (0.585), within
      // what a 0.1 error in it does to the gain (about 7 %).
      EXPECT_NEAR(vo2->model.input_offset, rest_on_the_line, 0.12) << "seed " << seed;
    }
  }
}

TEST(LiveIdentification, TracksBeforeMinuteFiveAndKeepsOutliersOut) {
  const std::vector<std::uint32_t> seeds = test::kSanitized ? std::vector<std::uint32_t>{11u} : std::vector<std::uint32_t>{11u, 12u};
  for (std::uint32_t seed : seeds) {
    const SessionRun r = run_session(LiveIdentificationOptions{}, seed);
    const LiveSnapshot* vo2 = last_of(r, LiveOutput::vo2);
    ASSERT_NE(vo2, nullptr) << "seed " << seed;
    EXPECT_EQ(vo2->column, "vo2_ml_min");
    EXPECT_EQ(vo2->state, identification::LiveState::tracking);
    EXPECT_EQ(vo2->model.order, 150);
    EXPECT_GT(vo2->model.gain, 0.0) << "VO2 rises with the input code";
    // The first snapshot comes before minute 5, on the 5-s beat.
    ASSERT_FALSE(r.snapshots.empty());
    EXPECT_LT(r.snapshots.front().t_s, 300.0);
    EXPECT_EQ(std::fmod(r.snapshots.front().t_s, 5.0), 0.0);
    // The athlete coughs and swallows (1 % each), and the causal median lags the steep
    // rises after a phase change (online_breath_filter_test.cpp measures about 11 % of
    // the good breaths flagged in the 90 s after a change): some flagged, well under a
    // fifth, where a change comes every 50 to 70 s.
    EXPECT_GT(r.outliers, 0) << "seed " << seed;
    EXPECT_LT(r.outliers, r.breaths / 5) << "seed " << seed;
  }
}

// Per kg is the model of the absolute values scaled by 1 / mass (fir.h scaled_output):
// the same numbers as the absolute run's divided by 70 kg, to rounding.
TEST(LiveIdentification, PerKgIsTheAbsoluteModelOverTheMass) {
  LiveIdentificationOptions o;
  o.mass_kg = 70.0;
  // 400 s under the sanitizers: 150 s of tracking, 30 snapshots per output, for time.
  const double end_s = test::kSanitized ? 400.0 : kSessionEnd_s;
  const SessionRun per_kg = run_session(o, 11, end_s);
  const SessionRun absolute = run_session(LiveIdentificationOptions{}, 11, end_s);
  ASSERT_EQ(per_kg.snapshots.size(), absolute.snapshots.size());
  for (LiveOutput out : {LiveOutput::vo2, LiveOutput::vco2}) {
    const LiveSnapshot* k = last_of(per_kg, out);
    const LiveSnapshot* a = last_of(absolute, out);
    ASSERT_NE(k, nullptr);
    ASSERT_NE(a, nullptr);
    EXPECT_EQ(k->column, out == LiveOutput::vo2 ? "vo2_ml_min_kg" : "vco2_ml_min_kg");
    EXPECT_NEAR(k->model.gain * 70.0, a->model.gain, 1e-9 * std::abs(a->model.gain));
    EXPECT_NEAR(k->model.noise_variance * 70.0 * 70.0, a->model.noise_variance, 1e-9 * a->model.noise_variance);
    EXPECT_EQ(k->model.time_index_s, a->model.time_index_s);
    EXPECT_EQ(k->model.fit, a->model.fit);
    EXPECT_NEAR(k->model.neg2_log_marglik - a->model.neg2_log_marglik,
                -2.0 * a->model.n_samples * std::log(70.0), 1e-6 * std::abs(a->model.neg2_log_marglik));
  }
}

TEST(LiveIdentification, RefusesOptionsItCannotRun) {
  LiveIdentificationOptions o;
  o.mass_kg = 0.0;
  EXPECT_FALSE(LiveIdentification::create(o).identification);
  o.mass_kg.reset();
  o.fir.window_samples = 100.0;  // below 2n
  const LiveIdentificationCreated c = LiveIdentification::create(o);
  EXPECT_FALSE(c.identification);
  EXPECT_NE(c.message.find("live FIR"), std::string::npos) << c.message;
}

}  // namespace
}  // namespace physiod::daemon::session
