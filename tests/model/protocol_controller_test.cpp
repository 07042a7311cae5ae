// The stairs protocol controller (model/protocol/controller.h) against scripted heart-rate
// and phase traces: each cue at its crossing plus the debounce, no flapping on noisy HR at a
// threshold, the safety stop and its priority, HR loss and recovery, periods, the 12-min
// session end, cues not followed, HRmax, and refused options.
//
// Random numbers: std::mt19937_64 (its output sequence is fixed by the standard) turned into
// uniforms and Box-Muller normals here, so the traces are the same with any standard library.
// Seeds are stated in each test.
#include "tests/support/rng.h"
#include "model/protocol/controller.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <utility>
#include <vector>

namespace physiod::protocol {
namespace {

using Rng = test::Rng64;

// HRmax 200 bpm (measured): upper 160, lower 120, ceiling 180, hysteresis 4 bpm.
ProtocolOptions options_hr_max_200() {
  ProtocolOptions o;
  o.hr_max_bpm = 200.0;
  return o;
}

ProtocolController make(const ProtocolOptions& o) {
  ProtocolControllerCreated c = ProtocolController::create(o);
  EXPECT_TRUE(c.controller.has_value()) << c.message;
  return *c.controller;
}

// A scripted session: breaths, phase changes, and a 1-Hz tick from 0 to end_s. At equal
// times the phase change goes first, then the breath, then the tick.
struct Script {
  std::vector<HrSample> hr;
  std::vector<PhaseChange> phases;
  double end_s = 0.0;
};

std::vector<ProtocolEvent> run(ProtocolController& c, const Script& s) {
  struct Item {
    double t_s;
    int order;
    std::size_t index;
  };
  std::vector<Item> items;
  for (std::size_t i = 0; i < s.phases.size(); ++i) items.push_back({s.phases[i].t_s, 0, i});
  for (std::size_t i = 0; i < s.hr.size(); ++i) items.push_back({s.hr[i].t_s, 1, i});
  for (int k = 0; k <= static_cast<int>(s.end_s); ++k) items.push_back({static_cast<double>(k), 2, 0});
  std::stable_sort(items.begin(), items.end(), [](const Item& a, const Item& b) {
    return a.t_s < b.t_s || (a.t_s == b.t_s && a.order < b.order);
  });
  std::vector<ProtocolEvent> events;
  for (const Item& it : items) {
    FeedResult r = it.order == 0   ? c.feed(s.phases[it.index])
                   : it.order == 1 ? c.feed(s.hr[it.index])
                                   : c.tick(it.t_s);
    for (ProtocolEvent& e : r.events) events.push_back(std::move(e));
  }
  return events;
}

std::vector<ProtocolEvent> of_kind(const std::vector<ProtocolEvent>& ev, EventKind k) {
  std::vector<ProtocolEvent> out;
  for (const ProtocolEvent& e : ev)
    if (e.kind == k) out.push_back(e);
  return out;
}

std::vector<ProtocolEvent> cues(const std::vector<ProtocolEvent>& ev, Cue cue) {
  std::vector<ProtocolEvent> out;
  for (const ProtocolEvent& e : ev)
    if (e.kind == EventKind::cue && e.cue == cue) out.push_back(e);
  return out;
}

// Breaths every interval_s from first_s to end_s with HR = f(t).
std::vector<HrSample> breaths(double first_s, double interval_s, double end_s, const std::function<double(double)>& f) {
  std::vector<HrSample> out;
  for (double t = first_s; t <= end_s; t += interval_s) out.push_back({t, f(t)});
  return out;
}

double ramp_to_170(double t) { return std::min(120.0 + 0.5 * t, 170.0); }

// The script's own smoothed crossing: the first breath at which the median of the last three
// raw values is beyond the threshold (above: sign +1, below: -1).
double smoothed_crossing_s(const std::vector<HrSample>& hr, double threshold_bpm, int sign) {
  for (std::size_t i = 2; i < hr.size(); ++i) {
    std::vector<double> w{hr[i - 2].hr_bpm, hr[i - 1].hr_bpm, hr[i].hr_bpm};
    std::sort(w.begin(), w.end());
    if (sign * (w[1] - threshold_bpm) > 0) return hr[i].t_s;
  }
  return kNoValue;
}

TEST(ProtocolController, HrMaxFormulaAndMeasuredOverride) {
  EXPECT_DOUBLE_EQ(hr_max_bpm_for_age(30.0), 185.25);  // 205.8 - 0.685 * 30
  EXPECT_DOUBLE_EQ(hr_max_bpm_for_age(60.0), 164.7);

  ProtocolOptions o;
  o.age_years = 40.0;  // HRmax 178.4
  ProtocolController by_age = make(o);
  EXPECT_DOUBLE_EQ(by_age.hr_max_bpm(), 178.4);
  EXPECT_NEAR(by_age.upper_bpm(), 142.72, 1e-9);
  EXPECT_NEAR(by_age.lower_bpm(), 107.04, 1e-9);
  EXPECT_NEAR(by_age.stop_bpm(), 160.56, 1e-9);
  EXPECT_NEAR(by_age.hysteresis_bpm(), 3.568, 1e-9);

  o.hr_max_bpm = 190.0;  // measured: wins over the formula
  ProtocolController measured = make(o);
  EXPECT_DOUBLE_EQ(measured.hr_max_bpm(), 190.0);
  EXPECT_DOUBLE_EQ(measured.upper_bpm(), 152.0);
  EXPECT_DOUBLE_EQ(measured.lower_bpm(), 114.0);
  EXPECT_DOUBLE_EQ(measured.stop_bpm(), 171.0);
  const FeedResult r = measured.start(0.0);
  ASSERT_EQ(r.events.size(), 1u);
  EXPECT_EQ(r.events[0].kind, EventKind::session_started);
  EXPECT_NE(r.events[0].reason.find("measured"), std::string::npos) << r.events[0].reason;
}

TEST(ProtocolController, RefusesBadOptionsWithAMessage) {
  const std::vector<std::function<void(ProtocolOptions&)>> bad = {
      [](ProtocolOptions& o) { o.hr_max_bpm.reset(); },
      [](ProtocolOptions& o) { o.age_years = -3.0; },
      [](ProtocolOptions& o) { o.baseline_s = -1.0; },
      [](ProtocolOptions& o) { o.baseline_s = o.session_s; },
      [](ProtocolOptions& o) { o.age_years = std::nan(""); },
      [](ProtocolOptions& o) { o.hr_max_bpm = 40.0; },
      [](ProtocolOptions& o) { o.upper_fraction = 0.55; },
      [](ProtocolOptions& o) { o.stop_fraction = 0.75; },
      [](ProtocolOptions& o) { o.lower_fraction = 0.0; },
      [](ProtocolOptions& o) { o.stop_fraction = 1.2; },
      [](ProtocolOptions& o) { o.hysteresis_fraction = 0.15; },
      [](ProtocolOptions& o) { o.hysteresis_fraction = -0.01; },
      [](ProtocolOptions& o) { o.median_breaths = 2; },
      [](ProtocolOptions& o) { o.median_breaths = 0; },
      [](ProtocolOptions& o) { o.debounce_s = -1.0; },
      [](ProtocolOptions& o) { o.debounce_s = std::nan(""); },
      [](ProtocolOptions& o) { o.hr_lost_s = 0.0; },
      [](ProtocolOptions& o) { o.hr_valid_min_bpm = 250.0; },
      [](ProtocolOptions& o) { o.session_s = 0.0; },
      [](ProtocolOptions& o) { o.session_s = std::numeric_limits<double>::infinity(); },
      [](ProtocolOptions& o) { o.follow_timeout_s = -20.0; },
      [](ProtocolOptions& o) { o.min_bout_s = 0.0; },
  };
  for (std::size_t i = 0; i < bad.size(); ++i) {
    ProtocolOptions o = options_hr_max_200();
    bad[i](o);
    const ProtocolControllerCreated c = ProtocolController::create(o);
    EXPECT_FALSE(c.controller.has_value()) << "case " << i;
    EXPECT_FALSE(c.message.empty()) << "case " << i;
    EXPECT_EQ(c.message, validate(o)) << "case " << i;
  }
  EXPECT_TRUE(ProtocolController::create(options_hr_max_200()).controller.has_value());
  ProtocolOptions by_age;
  by_age.age_years = 25.0;
  EXPECT_TRUE(ProtocolController::create(by_age).controller.has_value());
  EXPECT_FALSE(ProtocolController::create(ProtocolOptions{}).controller.has_value());  // no age, no HRmax
}

// Ascending throughout, HR a noise-free ramp 120 + 0.5 t bpm (capped at 170, below the
// ceiling): it crosses 160 bpm at t = 80 s.
// The cue must come at the script's smoothed crossing + debounce, within one breath, and
// never before the raw crossing + debounce.
TEST(ProtocolController, GoDownAtTheCrossingPlusDebounce) {
  for (const double interval_s : {2.0, 3.0, 4.0}) {
    SCOPED_TRACE(interval_s);
    ProtocolController c = make(options_hr_max_200());
    Script s;
    s.phases = {{0.0, ExercisePhase::ascending}};
    s.hr = breaths(1.0, interval_s, 150.0, ramp_to_170);
    s.end_s = 150.0;
    const std::vector<ProtocolEvent> ev = run(c, s);
    const std::vector<ProtocolEvent> down = cues(ev, Cue::go_down);
    ASSERT_EQ(down.size(), 1u);
    EXPECT_TRUE(cues(ev, Cue::go_up).empty());
    EXPECT_TRUE(cues(ev, Cue::stop).empty());
    const double t_x = smoothed_crossing_s(s.hr, 160.0, +1);
    const ProtocolEvent& e = down[0];
    EXPECT_GE(e.t_s, t_x + 5.0);
    EXPECT_LT(e.t_s, t_x + 5.0 + interval_s);
    EXPECT_GE(e.t_s, 80.0 + 5.0);
    EXPECT_DOUBLE_EQ(e.ref_t_s, t_x);
    EXPECT_DOUBLE_EQ(e.threshold_bpm, 160.0);
    EXPECT_GT(e.hr_bpm, 160.0);
    EXPECT_EQ(e.phase, ExercisePhase::ascending);
    EXPECT_NE(e.reason.find("upper threshold"), std::string::npos) << e.reason;
    EXPECT_EQ(c.last_cue(), Cue::go_down);
  }
  // The 3-s case exactly: smoothed crossing at the breath of 85 s, cue at 91 s.
  ProtocolController c = make(options_hr_max_200());
  Script s;
  s.phases = {{0.0, ExercisePhase::ascending}};
  s.hr = breaths(1.0, 3.0, 150.0, ramp_to_170);
  s.end_s = 150.0;
  const std::vector<ProtocolEvent> down = cues(run(c, s), Cue::go_down);
  ASSERT_EQ(down.size(), 1u);
  EXPECT_DOUBLE_EQ(down[0].t_s, 91.0);
  EXPECT_DOUBLE_EQ(down[0].duration_s, 6.0);
}

// Descending throughout, HR 150 - 0.5 t bpm: below 120 bpm at t = 60 s.
TEST(ProtocolController, GoUpAtTheCrossingPlusDebounce) {
  for (const double interval_s : {2.0, 3.0, 4.0}) {
    SCOPED_TRACE(interval_s);
    ProtocolController c = make(options_hr_max_200());
    Script s;
    s.phases = {{0.0, ExercisePhase::descending}};
    s.hr = breaths(0.5, interval_s, 120.0, [](double t) { return 150.0 - 0.5 * t; });
    s.end_s = 120.0;
    const std::vector<ProtocolEvent> ev = run(c, s);
    const std::vector<ProtocolEvent> up = cues(ev, Cue::go_up);
    ASSERT_EQ(up.size(), 1u);
    EXPECT_TRUE(cues(ev, Cue::go_down).empty());
    const double t_x = smoothed_crossing_s(s.hr, 120.0, -1);
    EXPECT_GE(up[0].t_s, t_x + 5.0);
    EXPECT_LT(up[0].t_s, t_x + 5.0 + interval_s);
    EXPECT_GE(up[0].t_s, 60.0 + 5.0);
    EXPECT_DOUBLE_EQ(up[0].threshold_bpm, 120.0);
    EXPECT_LT(up[0].hr_bpm, 120.0);
    EXPECT_EQ(up[0].phase, ExercisePhase::descending);
  }
}

// Level walking and rest count as neither direction: the same HR ramps give no cue.
TEST(ProtocolController, NoGoCueOnLevelOrAtRest) {
  for (const ExercisePhase p : {ExercisePhase::level, ExercisePhase::rest}) {
    ProtocolController c = make(options_hr_max_200());
    Script s;
    s.phases = {{0.0, p}};
    s.hr = breaths(1.0, 3.0, 100.0, [](double t) { return 150.0 + 0.2 * t; });  // 150 -> 170
    s.end_s = 100.0;
    const std::vector<ProtocolEvent> ev = run(c, s);
    EXPECT_TRUE(of_kind(ev, EventKind::cue).empty()) << to_string(p);
  }
}

// The rest baseline: resting at 80 bpm, the first go_up comes exactly baseline_s after
// the start (its own reason, HR not involved), is followed when the athlete climbs, and
// is not given when a cue came first (here: the athlete climbs early and its HR crosses
// the upper threshold) or the athlete already climbs.
TEST(ProtocolController, FirstGoUpWhenTheRestBaselineEnds) {
  for (const double baseline_s : {150.0, 60.0}) {
    ProtocolOptions o = options_hr_max_200();
    o.baseline_s = baseline_s;
    ProtocolController c = make(o);
    Script s;
    s.phases = {{0.0, ExercisePhase::rest}, {baseline_s + 4.0, ExercisePhase::ascending}};
    s.hr = breaths(1.0, 3.0, baseline_s + 30.0, [](double) { return 80.0; });
    s.end_s = baseline_s + 30.0;
    const std::vector<ProtocolEvent> ev = run(c, s);
    const std::vector<ProtocolEvent> ups = cues(ev, Cue::go_up);
    ASSERT_EQ(ups.size(), 1u) << baseline_s;
    EXPECT_EQ(ups[0].t_s, baseline_s);
    EXPECT_EQ(ups[0].duration_s, baseline_s);
    EXPECT_NE(ups[0].reason.find("rest baseline"), std::string::npos) << ups[0].reason;
    const std::vector<ProtocolEvent> followed = of_kind(ev, EventKind::cue_followed);
    ASSERT_EQ(followed.size(), 1u);
    EXPECT_EQ(followed[0].t_s, baseline_s + 4.0);
  }
  {  // climbing before the baseline ends: no go_up, the climb's own go_down instead
    ProtocolController c = make(options_hr_max_200());
    Script s;
    s.phases = {{0.0, ExercisePhase::rest}, {60.0, ExercisePhase::ascending}};
    s.hr = breaths(1.0, 3.0, 200.0, [](double t) { return t < 60.0 ? 80.0 : 80.0 + (t - 60.0); });
    s.end_s = 200.0;
    const std::vector<ProtocolEvent> ev = run(c, s);
    EXPECT_TRUE(cues(ev, Cue::go_up).empty());
    EXPECT_EQ(cues(ev, Cue::go_down).size(), 1u);
  }
}

// One or two wild breaths (170 bpm in a steady 150) while ascending: no cue. Without the
// median and the debounce the same trace cues at once, so the trace is able to fail.
TEST(ProtocolController, WildBreathsDoNotCue) {
  for (const std::vector<double>& wild : {std::vector<double>{61.0}, std::vector<double>{61.0, 64.0}}) {
    auto hr = [&wild](double t) { return std::find(wild.begin(), wild.end(), t) != wild.end() ? 170.0 : 150.0; };
    Script s;
    s.phases = {{0.0, ExercisePhase::ascending}};
    s.hr = breaths(1.0, 3.0, 120.0, hr);
    s.end_s = 120.0;
    ProtocolController c = make(options_hr_max_200());
    EXPECT_TRUE(of_kind(run(c, s), EventKind::cue).empty()) << wild.size() << " wild breath(s)";

    ProtocolOptions raw = options_hr_max_200();
    raw.median_breaths = 1;
    raw.debounce_s = 0.0;
    ProtocolController unprotected = make(raw);
    const std::vector<ProtocolEvent> down = cues(run(unprotected, s), Cue::go_down);
    ASSERT_EQ(down.size(), 1u);
    EXPECT_DOUBLE_EQ(down[0].t_s, 61.0);
  }
}

// Noisy HR hovering at the safety ceiling (180 + N(0, 1.5^2) bpm, breaths uniform in
// [2, 4] s, seed 7), level walking, 10 min: one stop and no stop_cleared. With no
// hysteresis, no debounce and no median the same trace flaps.
TEST(ProtocolController, NoFlappingOnNoisyHrAtTheCeiling) {
  Rng rng(7);
  Script s;
  s.phases = {{0.0, ExercisePhase::level}};
  for (double t = 1.0; t < 600.0; t += 2.0 + 2.0 * rng.uniform()) s.hr.push_back({t, 180.0 + 1.5 * rng.normal()});
  s.end_s = 600.0;

  ProtocolController c = make(options_hr_max_200());
  const std::vector<ProtocolEvent> ev = run(c, s);
  EXPECT_EQ(cues(ev, Cue::stop).size(), 1u);
  EXPECT_TRUE(of_kind(ev, EventKind::stop_cleared).empty());
  EXPECT_TRUE(c.stop_standing());

  ProtocolOptions bare = options_hr_max_200();
  bare.hysteresis_fraction = 0.0;
  bare.debounce_s = 0.0;
  bare.median_breaths = 1;
  ProtocolController flapping = make(bare);
  const std::vector<ProtocolEvent> ev_bare = run(flapping, s);
  EXPECT_GE(cues(ev_bare, Cue::stop).size(), 20u);
  EXPECT_GE(of_kind(ev_bare, EventKind::stop_cleared).size(), 20u);
}

// Noisy HR at the upper threshold (160 + N(0, 1.5^2) bpm, breaths uniform in [2, 4] s,
// seed 11). The athlete ascends 40 s (with a 3-s landing at 20 s) and descends 30 s, five
// times, regardless of the cues: exactly one go_down per ascent, each within it, and no go_up.
TEST(ProtocolController, OneGoDownPerAscentOnNoisyHrAtTheThreshold) {
  Rng rng(11);
  Script s;
  for (int k = 0; k < 5; ++k) {
    const double t0 = 70.0 * k;
    s.phases.push_back({t0, ExercisePhase::ascending});
    s.phases.push_back({t0 + 20.0, ExercisePhase::level});
    s.phases.push_back({t0 + 23.0, ExercisePhase::ascending});
    s.phases.push_back({t0 + 40.0, ExercisePhase::descending});
  }
  for (double t = 1.0; t < 350.0; t += 2.0 + 2.0 * rng.uniform()) s.hr.push_back({t, 160.0 + 1.5 * rng.normal()});
  s.end_s = 350.0;
  ProtocolController c = make(options_hr_max_200());
  const std::vector<ProtocolEvent> ev = run(c, s);
  const std::vector<ProtocolEvent> down = cues(ev, Cue::go_down);
  ASSERT_EQ(down.size(), 5u);
  for (int k = 0; k < 5; ++k) {
    EXPECT_GE(down[static_cast<std::size_t>(k)].t_s, 70.0 * k + 5.0);
    EXPECT_LT(down[static_cast<std::size_t>(k)].t_s, 70.0 * k + 40.0);
  }
  EXPECT_TRUE(cues(ev, Cue::go_up).empty());
  EXPECT_EQ(of_kind(ev, EventKind::cue_followed).size(), 5u);  // every ascent ends in a descent
}

// HR steps from 150 to 185 bpm at the breath of 31 s while ascending: upper and ceiling are
// crossed at once (smoothed at 34 s); only the stop is issued (40 s), never a go_down while
// it stands. The athlete rests at 45 s (followed); HR back to 150 from 61 s: cleared at 70 s.
TEST(ProtocolController, SafetyStopHasPriorityAndClears) {
  ProtocolController c = make(options_hr_max_200());
  Script s;
  s.phases = {{0.0, ExercisePhase::ascending}, {45.0, ExercisePhase::rest}};
  s.hr = breaths(1.0, 3.0, 120.0, [](double t) { return t >= 31.0 && t < 61.0 ? 185.0 : 150.0; });
  s.end_s = 120.0;
  const std::vector<ProtocolEvent> ev = run(c, s);
  const std::vector<ProtocolEvent> all_cues = of_kind(ev, EventKind::cue);
  ASSERT_EQ(all_cues.size(), 1u);
  const ProtocolEvent& stop = all_cues[0];
  EXPECT_EQ(stop.cue, Cue::stop);
  EXPECT_DOUBLE_EQ(stop.t_s, 40.0);
  EXPECT_DOUBLE_EQ(stop.ref_t_s, 34.0);
  EXPECT_DOUBLE_EQ(stop.threshold_bpm, 180.0);
  EXPECT_DOUBLE_EQ(stop.hr_bpm, 185.0);
  EXPECT_EQ(stop.phase, ExercisePhase::ascending);
  EXPECT_NE(stop.reason.find("safety ceiling"), std::string::npos) << stop.reason;
  const std::vector<ProtocolEvent> followed = of_kind(ev, EventKind::cue_followed);
  ASSERT_EQ(followed.size(), 1u);
  EXPECT_EQ(followed[0].cue, Cue::stop);
  EXPECT_DOUBLE_EQ(followed[0].duration_s, 5.0);
  const std::vector<ProtocolEvent> cleared = of_kind(ev, EventKind::stop_cleared);
  ASSERT_EQ(cleared.size(), 1u);
  EXPECT_DOUBLE_EQ(cleared[0].t_s, 70.0);
  EXPECT_DOUBLE_EQ(cleared[0].threshold_bpm, 176.0);
  EXPECT_TRUE(of_kind(ev, EventKind::cue_not_followed).empty());
  EXPECT_FALSE(c.stop_standing());
  EXPECT_EQ(c.counters().cues_stop, 1);
  EXPECT_EQ(c.counters().cues_go_down, 0);
}

// The stop in any phase: at rest it is already obeyed (nothing to follow); on the level it
// is not followed 20 s later. A go_down outstanding is superseded by the stop.
TEST(ProtocolController, SafetyStopInAnyPhase) {
  {
    ProtocolController c = make(options_hr_max_200());
    Script s;
    s.phases = {{0.0, ExercisePhase::rest}};
    s.hr = breaths(1.0, 3.0, 90.0, [](double) { return 185.0; });
    s.end_s = 90.0;
    const std::vector<ProtocolEvent> ev = run(c, s);
    ASSERT_EQ(cues(ev, Cue::stop).size(), 1u);
    EXPECT_TRUE(of_kind(ev, EventKind::cue_not_followed).empty());
    EXPECT_EQ(c.outstanding_cue(), Cue::none);
    EXPECT_TRUE(c.stop_standing());
  }
  {
    ProtocolController c = make(options_hr_max_200());
    Script s;
    s.phases = {{0.0, ExercisePhase::level}};
    s.hr = breaths(1.0, 3.0, 90.0, [](double) { return 185.0; });
    s.end_s = 90.0;
    const std::vector<ProtocolEvent> ev = run(c, s);
    const std::vector<ProtocolEvent> stop = cues(ev, Cue::stop);
    ASSERT_EQ(stop.size(), 1u);
    const std::vector<ProtocolEvent> nf = of_kind(ev, EventKind::cue_not_followed);
    ASSERT_EQ(nf.size(), 1u);
    EXPECT_EQ(nf[0].cue, Cue::stop);
    EXPECT_DOUBLE_EQ(nf[0].t_s, stop[0].t_s + 20.0);
  }
  {
    // Ascending: 165 bpm gives a go_down (7 s), then 185 bpm (from 10 s) a stop (19 s), which
    // takes over before the go_down's 20 s are up.
    ProtocolController c = make(options_hr_max_200());
    Script s;
    s.phases = {{0.0, ExercisePhase::ascending}};
    s.hr = breaths(1.0, 3.0, 90.0, [](double t) { return t < 10.0 ? 165.0 : 185.0; });
    s.end_s = 90.0;
    const std::vector<ProtocolEvent> ev = run(c, s);
    const std::vector<ProtocolEvent> all = of_kind(ev, EventKind::cue);
    ASSERT_EQ(all.size(), 2u);
    EXPECT_EQ(all[0].cue, Cue::go_down);
    EXPECT_DOUBLE_EQ(all[0].t_s, 7.0);
    EXPECT_EQ(all[1].cue, Cue::stop);
    EXPECT_DOUBLE_EQ(all[1].t_s, 19.0);
    const std::vector<ProtocolEvent> nf = of_kind(ev, EventKind::cue_not_followed);
    ASSERT_EQ(nf.size(), 1u);
    EXPECT_EQ(nf[0].cue, Cue::stop);  // the go_down was superseded before its 20 s
    EXPECT_EQ(c.outstanding_cue(), Cue::stop);
  }
}

// Breaths every 3 s to 60 s, none until 80 s (ticks every second): lost at the tick of 71 s
// (the gap first exceeds 10 s), recovered at the breath of 80 s. Missing values (NaN, 0 bpm)
// in the gap are breaths without HR. A gap of exactly 10 s (119 -> 129 s) gives nothing.
TEST(ProtocolController, HrLostWarningAndRecovery) {
  ProtocolController c = make(options_hr_max_200());
  Script s;
  s.phases = {{0.0, ExercisePhase::ascending}};
  s.hr = breaths(0.0, 3.0, 60.0, [](double) { return 140.0; });
  s.hr.push_back({64.0, std::nan("")});
  s.hr.push_back({68.0, 0.0});
  for (const HrSample& b : breaths(80.0, 3.0, 120.0, [](double) { return 140.0; })) s.hr.push_back(b);
  for (const HrSample& b : breaths(129.0, 3.0, 150.0, [](double) { return 140.0; })) s.hr.push_back(b);
  s.end_s = 150.0;
  const std::vector<ProtocolEvent> ev = run(c, s);
  const std::vector<ProtocolEvent> lost = of_kind(ev, EventKind::hr_lost);
  const std::vector<ProtocolEvent> back = of_kind(ev, EventKind::hr_recovered);
  ASSERT_EQ(lost.size(), 1u);
  ASSERT_EQ(back.size(), 1u);
  EXPECT_DOUBLE_EQ(lost[0].t_s, 71.0);
  EXPECT_DOUBLE_EQ(lost[0].ref_t_s, 60.0);
  EXPECT_DOUBLE_EQ(lost[0].duration_s, 11.0);
  EXPECT_TRUE(std::isnan(lost[0].hr_bpm));
  EXPECT_DOUBLE_EQ(back[0].t_s, 80.0);
  EXPECT_DOUBLE_EQ(back[0].duration_s, 20.0);
  EXPECT_EQ(c.hr_status(), HrStatus::ok);
  EXPECT_EQ(c.counters().hr_missing, 2);
  EXPECT_EQ(c.counters().hr_lost, 1);

  // No HR at all after an explicit start: lost 11 s later.
  ProtocolController silent = make(options_hr_max_200());
  silent.start(0.0);
  std::vector<ProtocolEvent> ev2;
  for (int t = 1; t <= 30; ++t)
    for (ProtocolEvent& e : silent.tick(t).events) ev2.push_back(e);
  const std::vector<ProtocolEvent> lost2 = of_kind(ev2, EventKind::hr_lost);
  ASSERT_EQ(lost2.size(), 1u);
  EXPECT_DOUBLE_EQ(lost2[0].t_s, 11.0);
  EXPECT_EQ(silent.hr_status(), HrStatus::lost);
}

// The smoothing restarts after a loss: 150 bpm before a 20-s gap, 170 after, ascending.
// The window holds only new breaths, so the hold starts at the first one (26 s) and the
// go_down comes at 32 s; with the stale 150s kept, the median would stay at 150 until 29 s.
TEST(ProtocolController, SmoothingRestartsAfterALoss) {
  ProtocolController c = make(options_hr_max_200());
  Script s;
  s.phases = {{0.0, ExercisePhase::ascending}};
  s.hr = {{0.0, 150.0}, {3.0, 150.0}, {6.0, 150.0}};
  s.end_s = 25.0;  // ticks to 25 s: lost at 17 s
  const std::vector<ProtocolEvent> before = run(c, s);
  ASSERT_EQ(of_kind(before, EventKind::hr_lost).size(), 1u);
  EXPECT_TRUE(std::isnan(c.smoothed_hr_bpm()));
  std::vector<ProtocolEvent> ev;
  for (const HrSample& b : breaths(26.0, 3.0, 40.0, [](double) { return 170.0; })) {
    for (ProtocolEvent& e : c.feed(b).events) ev.push_back(e);
    if (b.t_s == 26.0) {
      EXPECT_DOUBLE_EQ(c.smoothed_hr_bpm(), 170.0);
    }
  }
  ASSERT_EQ(of_kind(ev, EventKind::hr_recovered).size(), 1u);
  const std::vector<ProtocolEvent> down = cues(ev, Cue::go_down);
  ASSERT_EQ(down.size(), 1u);
  EXPECT_DOUBLE_EQ(down[0].t_s, 32.0);
  EXPECT_DOUBLE_EQ(down[0].ref_t_s, 26.0);
}

// Phases: rest to 20 s, then five cycles of ascent 50 s (a 3-s landing and a 2-s descending
// flicker inside) and descent 50 s (a 2-s ascending flicker inside), then an ascent of 60 s
// and a descent to the end of the 12-min session: 6 periods, 5 confirmed 5 s (min_bout_s)
// into the next ascent, the last at the session end.
TEST(ProtocolController, CountsPeriodsIgnoringLandingsAndFlickers) {
  ProtocolController c = make(options_hr_max_200());
  Script s;
  s.phases.push_back({0.0, ExercisePhase::rest});
  for (int k = 0; k < 5; ++k) {
    const double t0 = 20.0 + 100.0 * k;
    s.phases.push_back({t0, ExercisePhase::ascending});
    s.phases.push_back({t0 + 15.0, ExercisePhase::level});
    s.phases.push_back({t0 + 18.0, ExercisePhase::ascending});
    s.phases.push_back({t0 + 30.0, ExercisePhase::descending});
    s.phases.push_back({t0 + 32.0, ExercisePhase::ascending});
    s.phases.push_back({t0 + 50.0, ExercisePhase::descending});
    s.phases.push_back({t0 + 70.0, ExercisePhase::ascending});
    s.phases.push_back({t0 + 72.0, ExercisePhase::descending});
  }
  s.phases.push_back({520.0, ExercisePhase::ascending});
  s.phases.push_back({580.0, ExercisePhase::descending});
  s.hr = breaths(0.0, 3.0, 800.0, [](double) { return 140.0; });
  s.end_s = 800.0;
  const std::vector<ProtocolEvent> ev = run(c, s);
  const std::vector<ProtocolEvent> periods = of_kind(ev, EventKind::period_completed);
  ASSERT_EQ(periods.size(), 6u);
  for (int k = 0; k < 5; ++k) {
    const ProtocolEvent& p = periods[static_cast<std::size_t>(k)];
    EXPECT_DOUBLE_EQ(p.ref_t_s, 20.0 + 100.0 * k) << k;
    EXPECT_DOUBLE_EQ(p.duration_s, 100.0) << k;
    EXPECT_DOUBLE_EQ(p.t_s, 20.0 + 100.0 * (k + 1) + 5.0) << k;
    EXPECT_EQ(p.periods, k + 1);
  }
  EXPECT_DOUBLE_EQ(periods[5].t_s, 720.0);
  EXPECT_DOUBLE_EQ(periods[5].ref_t_s, 520.0);
  EXPECT_DOUBLE_EQ(periods[5].duration_s, 200.0);
  const std::vector<ProtocolEvent> end = of_kind(ev, EventKind::session_ended);
  ASSERT_EQ(end.size(), 1u);
  EXPECT_EQ(end[0].periods, 6);
  EXPECT_EQ(c.periods(), 6);

  // An ascent alone, or level walking alone, is no period.
  for (const ExercisePhase p : {ExercisePhase::ascending, ExercisePhase::level}) {
    ProtocolController one = make(options_hr_max_200());
    Script s1;
    s1.phases = {{0.0, p}, {100.0, ExercisePhase::rest}};
    s1.hr = breaths(0.0, 3.0, 800.0, [](double) { return 140.0; });
    s1.end_s = 800.0;
    run(one, s1);
    EXPECT_EQ(one.periods(), 0) << to_string(p);
  }
  // Nor an ascent with three 2-s descending flickers (6 s in all, but none of 5 s).
  ProtocolController flickers = make(options_hr_max_200());
  Script s2;
  for (const double t0 : {0.0, 20.0, 40.0}) {
    s2.phases.push_back({t0, ExercisePhase::ascending});
    s2.phases.push_back({t0 + 10.0, ExercisePhase::descending});
    s2.phases.push_back({t0 + 12.0, ExercisePhase::ascending});
  }
  s2.phases.push_back({60.0, ExercisePhase::rest});
  s2.hr = breaths(0.0, 3.0, 800.0, [](double) { return 140.0; });
  s2.end_s = 800.0;
  run(flickers, s2);
  EXPECT_EQ(flickers.periods(), 0);
  EXPECT_EQ(flickers.period_state(), PeriodState::ascent);
}

// The session ends 720 s after the first sample (5 s here) or an explicit start; later
// inputs are ignored. An input past the end dates the end event at the end.
TEST(ProtocolController, SessionEndsAfterTwelveMinutes) {
  ProtocolController c = make(options_hr_max_200());
  Script s;
  s.hr = breaths(5.0, 3.0, 900.0, [](double) { return 130.0; });
  s.end_s = 900.0;
  const std::vector<ProtocolEvent> ev = run(c, s);
  ASSERT_FALSE(ev.empty());
  EXPECT_EQ(ev.front().kind, EventKind::session_started);
  EXPECT_DOUBLE_EQ(ev.front().t_s, 5.0);
  const std::vector<ProtocolEvent> end = of_kind(ev, EventKind::session_ended);
  ASSERT_EQ(end.size(), 1u);
  EXPECT_DOUBLE_EQ(end[0].t_s, 725.0);
  EXPECT_DOUBLE_EQ(end[0].ref_t_s, 5.0);
  EXPECT_DOUBLE_EQ(end[0].duration_s, 720.0);
  EXPECT_EQ(ev.back().kind, EventKind::session_ended);  // nothing after it
  EXPECT_EQ(c.state(), ProtocolState::ended);
  EXPECT_EQ(c.feed(HrSample{901.0, 130.0}).status, InputStatus::after_end);
  EXPECT_EQ(c.tick(902.0).status, InputStatus::after_end);

  ProtocolController explicit_start = make(options_hr_max_200());
  EXPECT_TRUE(explicit_start.tick(50.0).events.empty());  // the clock alone starts nothing
  EXPECT_EQ(explicit_start.state(), ProtocolState::waiting_start);
  EXPECT_EQ(explicit_start.start(100.0).events.size(), 1u);
  EXPECT_EQ(explicit_start.start(101.0).status, InputStatus::already_started);
  explicit_start.feed(HrSample{110.0, 130.0});
  EXPECT_TRUE(of_kind(explicit_start.tick(819.5).events, EventKind::session_ended).empty());
  EXPECT_EQ(explicit_start.state(), ProtocolState::running);
  const FeedResult late = explicit_start.tick(1000.0);  // a long silence past the end
  EXPECT_EQ(late.status, InputStatus::after_end);
  const std::vector<ProtocolEvent> end2 = of_kind(late.events, EventKind::session_ended);
  ASSERT_EQ(end2.size(), 1u);
  EXPECT_DOUBLE_EQ(end2[0].t_s, 820.0);
}

// The go_down of the ramp test comes at 91 s. Not followed (the athlete keeps climbing,
// with a landing): flagged at 111 s. Followed at 101 s: cue_followed with a 10-s latency and
// no flag. Followed late (116 s): flagged at 111 s, then followed with a 25-s latency.
TEST(ProtocolController, CueNotFollowedAfterTwentySecondsAndNotWhenFollowed) {
  auto script = [&](std::vector<PhaseChange> phases) {
    Script s;
    s.phases = std::move(phases);
    s.hr = breaths(1.0, 3.0, 200.0, ramp_to_170);
    s.end_s = 200.0;
    return s;
  };
  {
    ProtocolController c = make(options_hr_max_200());
    const std::vector<ProtocolEvent> ev =
        run(c, script({{0.0, ExercisePhase::ascending}, {100.0, ExercisePhase::level}, {103.0, ExercisePhase::ascending}}));
    const std::vector<ProtocolEvent> nf = of_kind(ev, EventKind::cue_not_followed);
    ASSERT_EQ(nf.size(), 1u);
    EXPECT_EQ(nf[0].cue, Cue::go_down);
    EXPECT_DOUBLE_EQ(nf[0].t_s, 111.0);
    EXPECT_DOUBLE_EQ(nf[0].ref_t_s, 91.0);
    EXPECT_DOUBLE_EQ(nf[0].duration_s, 20.0);
    EXPECT_NE(nf[0].reason.find("expected descending"), std::string::npos) << nf[0].reason;
    EXPECT_TRUE(of_kind(ev, EventKind::cue_followed).empty());
    EXPECT_EQ(cues(ev, Cue::go_down).size(), 1u);  // not repeated while outstanding
  }
  {
    ProtocolController c = make(options_hr_max_200());
    const std::vector<ProtocolEvent> ev = run(c, script({{0.0, ExercisePhase::ascending}, {101.0, ExercisePhase::descending}}));
    EXPECT_TRUE(of_kind(ev, EventKind::cue_not_followed).empty());
    const std::vector<ProtocolEvent> f = of_kind(ev, EventKind::cue_followed);
    ASSERT_EQ(f.size(), 1u);
    EXPECT_DOUBLE_EQ(f[0].duration_s, 10.0);
    EXPECT_EQ(c.outstanding_cue(), Cue::none);
  }
  {
    ProtocolController c = make(options_hr_max_200());
    const std::vector<ProtocolEvent> ev = run(c, script({{0.0, ExercisePhase::ascending}, {116.0, ExercisePhase::descending}}));
    const std::vector<ProtocolEvent> nf = of_kind(ev, EventKind::cue_not_followed);
    const std::vector<ProtocolEvent> f = of_kind(ev, EventKind::cue_followed);
    ASSERT_EQ(nf.size(), 1u);
    ASSERT_EQ(f.size(), 1u);
    EXPECT_DOUBLE_EQ(nf[0].t_s, 111.0);
    EXPECT_DOUBLE_EQ(f[0].duration_s, 25.0);
  }
}

// Closed loop: a simulated athlete (HR a first-order lag, tau 25 s, towards 88 % of HRmax
// ascending, 50 % descending, 70 % on landings; noise 1.5 bpm SD; breaths uniform in [2, 4] s,
// 5 % missed; seed 2024) who obeys each go cue after 4 s, for a 12-min session. The cues
// alternate go_down, go_up, ...; each is beyond its threshold; no stop, nothing unfollowed;
// the periods counted equal the script's own count of completed ascent + descent pairs.
TEST(ProtocolController, ClosedLoopSessionAlternatesCuesAndCountsPeriods) {
  Rng rng(2024);
  ProtocolController c = make(options_hr_max_200());
  std::vector<ProtocolEvent> ev;
  auto take = [&ev](FeedResult r) {
    for (ProtocolEvent& e : r.events) ev.push_back(std::move(e));
  };
  ExercisePhase athlete = ExercisePhase::ascending;
  double hr = 110.0, next_breath_s = 1.0, turn_at_s = kNoValue;
  ExercisePhase turn_to = athlete;
  std::vector<std::pair<double, ExercisePhase>> log{{0.0, athlete}};
  take(c.feed(PhaseChange{0.0, athlete}));
  const double dt = 0.1;
  for (int step = 1; step <= 7500; ++step) {
    const double t = step * dt;
    const double target = athlete == ExercisePhase::ascending ? 176.0 : athlete == ExercisePhase::descending ? 100.0 : 140.0;
    hr += (target - hr) * (1.0 - std::exp(-dt / 25.0));
    if (std::isfinite(turn_at_s) && t >= turn_at_s - 1e-9) {
      athlete = turn_to;
      turn_at_s = kNoValue;
      log.emplace_back(t, athlete);
      take(c.feed(PhaseChange{t, athlete}));
    }
    if (t >= next_breath_s - 1e-9) {
      if (rng.uniform() >= 0.05) {
        const std::size_t before = ev.size();
        take(c.feed(HrSample{t, hr + 1.5 * rng.normal()}));
        for (std::size_t i = before; i < ev.size(); ++i) {
          if (ev[i].kind != EventKind::cue) continue;
          turn_to = ev[i].cue == Cue::go_down ? ExercisePhase::descending : ExercisePhase::ascending;
          turn_at_s = t + 4.0;
        }
      }
      next_breath_s = t + 2.0 + 2.0 * rng.uniform();
    }
    if (step % 10 == 0) take(c.tick(std::round(t)));
  }
  const std::vector<ProtocolEvent> all = of_kind(ev, EventKind::cue);
  ASSERT_GE(all.size(), 8u);
  for (std::size_t i = 0; i < all.size(); ++i) {
    EXPECT_EQ(all[i].cue, i % 2 == 0 ? Cue::go_down : Cue::go_up) << i;
    if (all[i].cue == Cue::go_down) {
      EXPECT_GT(all[i].hr_bpm, 160.0);
    } else {
      EXPECT_LT(all[i].hr_bpm, 120.0);
    }
    EXPECT_LE(all[i].t_s, 720.0);
  }
  EXPECT_TRUE(of_kind(ev, EventKind::cue_not_followed).empty());
  EXPECT_EQ(of_kind(ev, EventKind::session_ended).size(), 1u);
  // The script's count: descents after an ascent that began at least min_bout_s (5 s) before
  // the end (each then completes, by the next ascent or by the end).
  int truth = 0;
  for (std::size_t i = 1; i < log.size(); ++i)
    if (log[i].second == ExercisePhase::descending && log[i - 1].second == ExercisePhase::ascending && log[i].first <= 715.0) ++truth;
  EXPECT_EQ(c.periods(), truth);
  EXPECT_GE(truth, 4);
}

TEST(ProtocolController, RefusesOutOfOrderInputAndUnknownPhases) {
  ProtocolController c = make(options_hr_max_200());
  EXPECT_EQ(c.feed(HrSample{10.0, 120.0}).status, InputStatus::used);
  EXPECT_EQ(c.feed(HrSample{9.0, 120.0}).status, InputStatus::refused);
  EXPECT_EQ(c.tick(8.0).status, InputStatus::refused);
  EXPECT_EQ(c.feed(PhaseChange{11.0, static_cast<ExercisePhase>(7)}).status, InputStatus::refused);
  EXPECT_EQ(c.feed(PhaseChange{11.0, ExercisePhase::rest}).status, InputStatus::phase_repeated);
  EXPECT_EQ(c.feed(PhaseChange{12.0, ExercisePhase::ascending}).status, InputStatus::used);
  EXPECT_EQ(c.counters().refused, 3);
  EXPECT_EQ(exercise_phase_from_code(3), ExercisePhase::level);
  EXPECT_FALSE(exercise_phase_from_code(4).has_value());
}

}  // namespace
}  // namespace physiod::protocol
