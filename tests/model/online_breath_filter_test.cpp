// The live breath filter (model/signal/online_breath_filter.h): by hand, its refusals, a
// sustained step, and its agreement with the offline cleaning of `physio kinetics` on
// whippr's example_cosmed record and with injected outliers on the virtual athlete.
#include "model/signal/online_breath_filter.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <limits>
#include <set>
#include <sstream>
#include <string>

#include "model/common/exercise_phase.h"
#include "model/kinetics/kinetics_analysis.h"
#include "model/kinetics/virtual_athlete.h"
#include "model/signal/breath_cleaning.h"
#include "model/signal/breath_record.h"
#include "model/signal/resample.h"
#include "tests/support/rng.h"
#include "tests/support/test_data.h"
#include "tests/support/whippr_record.h"

namespace physiod::signal {
namespace {

OnlineBreathFilter make(const OnlineBreathFilterOptions& o = {}) {
  OnlineBreathFilterCreated c = OnlineBreathFilter::create(o);
  if (!c.filter) throw std::runtime_error("refused options: " + c.message);
  return std::move(*c.filter);
}

// The breath at each index flagged outlier by the filter.
std::set<std::size_t> flagged(const Series& s, const OnlineBreathFilterOptions& o) {
  OnlineBreathFilter f = make(o);
  std::set<std::size_t> out;
  for (std::size_t i = 0; i < s.t_s.size(); ++i)
    if (f.feed(s.t_s[i], s.value[i]).verdict == BreathVerdict::outlier) out.insert(i);
  return out;
}

TEST(OnlineBreathFilter, MedianAndScaledMadByHand) {
  OnlineBreathFilterOptions o;
  o.window = 5;
  o.min_count = 5;
  o.k = 3.0;
  o.floor_relative = 0.0;
  OnlineBreathFilter f = make(o);
  // Window {100, 104, 98, 102, 96}: median 100, |x - 100| = {0, 4, 2, 2, 4}, MAD 2,
  // scale 1.4826 * 2 = 2.9652, band 100 +- 8.8956.
  const double w[] = {100, 104, 98, 102, 96};
  for (int i = 0; i < 5; ++i) {
    const BreathJudgement j = f.feed(3.0 * i, w[i]);
    EXPECT_EQ(j.verdict, BreathVerdict::warming_up) << i;
    EXPECT_EQ(j.window_count, static_cast<std::size_t>(i));
  }
  BreathJudgement j = f.feed(15.0, 108.8);
  EXPECT_EQ(j.verdict, BreathVerdict::accepted);
  EXPECT_DOUBLE_EQ(j.centre, 100.0);
  EXPECT_DOUBLE_EQ(j.scale, 1.4826 * 2.0);
  EXPECT_DOUBLE_EQ(j.hi, 100.0 + 3.0 * 1.4826 * 2.0);
  EXPECT_DOUBLE_EQ(j.lo, 100.0 - 3.0 * 1.4826 * 2.0);
  EXPECT_TRUE(j.reason.empty());
  // The window is now {104, 98, 102, 96, 108.8}: median 102, deviations {2, 4, 0, 6, 6.8}, MAD 4.
  j = f.feed(18.0, 80.0);
  EXPECT_EQ(j.verdict, BreathVerdict::outlier);
  EXPECT_DOUBLE_EQ(j.centre, 102.0);
  EXPECT_DOUBLE_EQ(j.scale, 1.4826 * 4.0);
  EXPECT_NE(j.reason.find("below median 102"), std::string::npos) << j.reason;
  // Even window (min_count 4 of 6): the median is the mean of the two middle values.
  o.window = 6;
  o.min_count = 4;
  OnlineBreathFilter g = make(o);
  const double v[] = {1, 2, 4, 10};
  for (int i = 0; i < 4; ++i) g.feed(i, v[i]);
  j = g.feed(4.0, 3.0);
  EXPECT_DOUBLE_EQ(j.centre, 3.0);                 // (2 + 4) / 2
  EXPECT_DOUBLE_EQ(j.scale, 1.4826 * 1.5);         // deviations {2, 1, 1, 7}: (1 + 2) / 2
}

TEST(OnlineBreathFilter, TrendCentreFollowsARampByHand) {
  // x = 10 t, breaths 3 s apart: every pairwise slope is 10, so the repeated-median line
  // is the ramp itself, its residuals are 0 and the scale is the absolute floor (1).
  OnlineBreathFilterOptions o;
  o.centre = BandCentre::trend;
  o.window = 5;
  o.min_count = 5;
  o.floor_relative = 0.0;
  o.floor_absolute = 1.0;
  OnlineBreathFilter f = make(o);
  OnlineBreathFilterOptions m = o;
  m.centre = BandCentre::median;
  OnlineBreathFilter g = make(m);
  for (int i = 0; i < 5; ++i) f.feed(3.0 * i, 30.0 * i), g.feed(3.0 * i, 30.0 * i);
  BreathJudgement j = f.feed(15.0, 153.0);
  EXPECT_EQ(j.verdict, BreathVerdict::accepted);
  EXPECT_DOUBLE_EQ(j.centre, 150.0);
  EXPECT_DOUBLE_EQ(j.scale, 1.0);
  EXPECT_EQ(f.feed(18.0, 185.0).verdict, BreathVerdict::outlier);  // 5 above the line 180
  // The median of the same window lags the ramp by 3 breaths (60 against 150), and the
  // ramp widens its scale: deviations {60, 30, 0, 30, 60}, MAD 30.
  j = g.feed(15.0, 153.0);
  EXPECT_DOUBLE_EQ(j.centre, 60.0);
  EXPECT_DOUBLE_EQ(j.scale, 1.4826 * 30.0);
}

TEST(OnlineBreathFilter, FloorKeepsAConstantSeriesAccepted) {
  OnlineBreathFilterOptions o;
  o.floor_relative = 0.02;
  OnlineBreathFilter f = make(o);
  for (int i = 0; i < 20; ++i) f.feed(3.0 * i, 500.0);
  // MAD 0: the scale is 2 % of 500 = 10, so 520 (2 floors out of k = 4) stays.
  BreathJudgement j = f.feed(60.0, 520.0);
  EXPECT_EQ(j.verdict, BreathVerdict::accepted);
  EXPECT_DOUBLE_EQ(j.scale, 10.0);
  o.floor_relative = 0.0;
  o.floor_absolute = 25.0;  // ml/min
  OnlineBreathFilter g = make(o);
  for (int i = 0; i < 20; ++i) g.feed(3.0 * i, 500.0);
  j = g.feed(60.0, 599.0);
  EXPECT_EQ(j.verdict, BreathVerdict::accepted);
  EXPECT_EQ(g.feed(63.0, 601.0).verdict, BreathVerdict::outlier);
  // Without floors a constant window rejects any other value.
  o.floor_absolute = 0.0;
  OnlineBreathFilter h = make(o);
  for (int i = 0; i < 20; ++i) h.feed(3.0 * i, 500.0);
  EXPECT_EQ(h.feed(60.0, 500.5).verdict, BreathVerdict::outlier);
  EXPECT_EQ(h.feed(63.0, 500.0).verdict, BreathVerdict::accepted);
}

TEST(OnlineBreathFilter, RefusesBadOptionsAndBadBreaths) {
  const auto refused = [](OnlineBreathFilterOptions o) { return !OnlineBreathFilter::create(o).filter.has_value(); };
  OnlineBreathFilterOptions o;
  EXPECT_FALSE(refused(o));
  o.min_count = 2;
  EXPECT_TRUE(refused(o));
  o = {};
  o.window = o.min_count - 1;
  EXPECT_TRUE(refused(o));
  o = {};
  o.k = 0.0;
  EXPECT_TRUE(refused(o));
  o.k = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(refused(o));
  o = {};
  o.floor_relative = -0.1;
  EXPECT_TRUE(refused(o));
  o = {};
  o.floor_absolute = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(refused(o));
  EXPECT_FALSE(OnlineBreathFilter::create(o).message.empty());

  OnlineBreathFilter f = make();
  EXPECT_EQ(f.feed(1.0, 100.0).verdict, BreathVerdict::warming_up);
  EXPECT_EQ(f.feed(2.0, std::nan("")).verdict, BreathVerdict::bad_input);
  EXPECT_EQ(f.feed(std::numeric_limits<double>::infinity(), 1.0).verdict, BreathVerdict::bad_input);
  const BreathJudgement back = f.feed(1.0, 100.0);
  EXPECT_EQ(back.verdict, BreathVerdict::bad_input);
  EXPECT_NE(back.reason.find("not after"), std::string::npos) << back.reason;
  EXPECT_EQ(f.window_count(), 1u);  // bad breaths do not enter the window
}

// A sustained doubling (rest 1000 -> exercise 2000 ml/min, 3 % noise) is accepted within
// window / 2 + 1 breaths, and stays accepted: the window holds the raw breaths.
TEST(OnlineBreathFilter, AcceptsASustainedStepWithinHalfAWindow) {
  const OnlineBreathFilterOptions o;
  OnlineBreathFilter f = make(o);
  Rng rng(5);
  int first_accepted_after = -1, flagged_after = 0;
  for (int i = 0; i < 200; ++i) {
    const double level = i < 100 ? 1000.0 : 2000.0;
    const BreathJudgement j = f.feed(3.0 * i, level * (1.0 + 0.03 * rng.normal()));
    if (i < 100) continue;
    if (j.verdict == BreathVerdict::outlier) ++flagged_after;
    if (j.verdict == BreathVerdict::accepted && first_accepted_after < 0) first_accepted_after = i - 100;
    if (i >= 100 + o.window) {
      EXPECT_EQ(j.verdict, BreathVerdict::accepted) << "breath " << i;
    }
  }
  std::cout << "[ measured ] step 1000 -> 2000: first accepted " << first_accepted_after << " breaths after the step, "
            << flagged_after << " flagged\n";
  EXPECT_GE(first_accepted_after, 0);
  EXPECT_LE(first_accepted_after, o.window / 2 + 1);
  EXPECT_LE(flagged_after, o.window / 2 + 1);
}

// ---------------------------------------------------------------------------------------
// Agreement with the offline cleaning.

using test::whippr_vo2;

std::set<std::size_t> offline_local_sd_outliers(const Series& s, double k) {
  const Cleaned c = clean_local_sd(s, {5, k});
  EXPECT_EQ(c.status, CleaningStatus::ok) << c.message;
  std::set<std::size_t> out;
  for (const auto& r : c.removed) out.insert(r.index);
  return out;
}

std::size_t common(const std::set<std::size_t>& a, const std::set<std::size_t>& b) {
  std::size_t n = 0;
  for (std::size_t i : a) n += b.count(i);
  return n;
}

// How far outside the band's centre a removed breath is, in the band's SDs (a 0.95 band
// is +- 1.96 SD wide, near enough for this count).
double band_z(const RemovedBreath& r) {
  const double mid = 0.5 * (r.lower + r.upper), sd = 0.5 * (r.upper - r.lower) / 1.96;
  return std::abs(r.value - mid) / sd;
}

struct Removed {
  std::set<std::size_t> all, beyond3, beyond4;
};

Removed band_removed(const Series& s) {
  kinetics::KineticsOptions o;
  o.onsets_s = {360, 1080, 1800};
  const kinetics::KineticsAnalysis a = kinetics::analyse_kinetics(s, o);
  EXPECT_EQ(a.status, kinetics::KineticsStatus::ok) << a.message;
  Removed out;
  for (const auto& t : a.transitions)
    for (const auto& r : t.removed) {
      out.all.insert(r.index);
      if (band_z(r) >= 3) out.beyond3.insert(r.index);
      if (band_z(r) >= 4) out.beyond4.insert(r.index);
    }
  return out;
}

bool on_transient(double t) {
  for (double step : {360.0, 720.0, 1080.0, 1440.0, 1800.0})
    if (t >= step && t < step + 60.0) return true;
  return false;
}

// The defaults (median centre, window 15, k 4, min_count 8) were chosen by a sweep of
// window {9, 11, 15, 21, 31} x k {2, 2.5, 3, 3.5, 4, 5} x centre {median, trend} on this
// record and on the athlete below, for: every breath the offline local 4-SD rule removes
// also flagged, few flags the offline band does not make, none on the first 60 s after a
// step (a flagged rise is lost to the model), and the athlete's injected outliers found.
// At k 4, window 15 was the smallest with 6/6 of the local rule's and no flag on a
// transient that the band does not make; 9 and 11 flagged 20 and 15 breaths the band keeps
// (15: 7; a MAD of fewer breaths is a noisier scale) and 21 and 31 lagged the steps (5 and
// 13 such flags on transients). At window 15, k 3.5 and 3 flagged 13 and 31 breaths the
// band keeps; k 5 missed 4 of the local rule's 6. The trend centre found more of the athlete's
// outliers (131 against 110 of 137, the difference on transients) but flagged 4 times as
// many of its clean breaths off the transients (61 against 14 of 2762) and 3 times as
// many breaths the band keeps here (21 against 7).
// The band at 0.95 removes about 5 % of clean breaths by design (+- 1.96 SD): a 4-SD rule
// is not meant to find those, so the band's removals are compared from 3 band SDs out.
TEST(OnlineBreathFilter, AgreesWithTheOfflineCleaningOnWhippr) {
  const Series s = whippr_vo2();
  ASSERT_EQ(s.t_s.size(), 754u);
  const Removed band = band_removed(s);
  const std::set<std::size_t> lsd = offline_local_sd_outliers(s, 4.0);
  const std::set<std::size_t> on = flagged(s, {});
  int extra = 0, extra_on_transients = 0;
  for (std::size_t i : on)
    if (!band.all.count(i) && !lsd.count(i)) ++extra, extra_on_transients += on_transient(s.t_s[i]);
  std::cout << "[ measured ] whippr VO2, " << s.t_s.size() << " breaths, online median +- 4 SD of 15: " << on.size()
            << " flagged; of the local 4-SD rule's " << common(lsd, on) << "/" << lsd.size() << "; of the 0.95 band's "
            << common(band.all, on) << "/" << band.all.size() << " (from 3 band SDs out " << common(band.beyond3, on) << "/"
            << band.beyond3.size() << "); flagged by neither: " << extra << " (" << extra_on_transients
            << " in the 60 s after a step)\n";
  ASSERT_GE(lsd.size(), 4u);
  EXPECT_GE(common(lsd, on), (lsd.size() * 9 + 9) / 10) << "at least 90 % of the local 4-SD rule's";
  ASSERT_GE(band.beyond3.size(), 5u);
  EXPECT_GE(common(band.beyond3, on) * 10, band.beyond3.size() * 6) << "at least 60 % of the band's from 3 SDs out";
  EXPECT_LE(extra, 15) << "at most 2 % of the breaths flagged by neither offline rule";
  EXPECT_LE(extra_on_transients, 3);
}

// The virtual athlete's VO2 on a stair session without its own artefacts, with outliers
// injected at known breaths from a seeded Rng: each breath with probability 3 %, half of
// them moderate (x (1 +- 0.3 to 0.6): 5 to 10 noise SDs, the athlete's noise being 6 %)
// and half gross (a cough x 2 to 3, a swallowed breath x 0.2 to 0.4).
struct Athlete {
  Series s;
  std::set<std::size_t> injected;
  std::vector<bool> transient;  // within 90 s after a phase change (TD + 2.5 tau of VO2)
};

Athlete athlete(std::uint32_t seed) {
  kinetics::AthleteOptions ao;
  ao.seed = seed;
  ao.artefacts = false;
  kinetics::VirtualAthlete va(ao);
  // Rest 180 s, then 4 rounds of ascending 240 s, descending 180 s, rest 240 s.
  std::vector<std::pair<double, ExercisePhase>> schedule = {{180.0, ExercisePhase::rest}};
  for (int r = 0; r < 4; ++r) {
    const double t0 = schedule.back().first;
    schedule.push_back({t0 + 240.0, ExercisePhase::ascending});
    schedule.push_back({t0 + 420.0, ExercisePhase::descending});
    schedule.push_back({t0 + 660.0, ExercisePhase::rest});
  }
  Athlete a;
  Rng rng(seed + 1000);
  double from = 0.0;
  for (const auto& [until, phase] : schedule) {
    for (const BreathRecord& b : va.advance_to(until, phase)) {
      double v = *b.vo2_ml_min;
      if (rng.uniform() < 0.03) {
        const bool up = rng.uniform() < 0.5;
        if (rng.uniform() < 0.5) v *= up ? 1.0 + rng.uniform(0.3, 0.6) : 1.0 - rng.uniform(0.3, 0.6);
        else v *= up ? rng.uniform(2.0, 3.0) : rng.uniform(0.2, 0.4);
        a.injected.insert(a.s.t_s.size());
      }
      a.s.t_s.push_back(b.t_s);
      a.s.value.push_back(v);
      a.transient.push_back(b.t_s - from < 90.0 && from > 0.0);
    }
    from = until;
  }
  return a;
}

// The defaults on 5 seeds of the athlete. Off the transients (90 s after each phase
// change) the rule must find the injected outliers and flag few clean breaths; on them
// the median lags a stair's rise (rest to ascending is 1.3 to 8.8 MET, about 10 noise SDs
// a breath at first) and flags its first breaths: counted, and bounded.
TEST(OnlineBreathFilter, FindsInjectedOutliersOnTheVirtualAthlete) {
  std::size_t inj = 0, inj_steady = 0, found = 0, found_steady = 0, clean_steady = 0, clean_transient = 0, fp_steady = 0,
              fp_transient = 0, found_lsd = 0;
  for (std::uint32_t seed = 1; seed <= 5; ++seed) {
    const Athlete a = athlete(seed);
    const std::set<std::size_t> on = flagged(a.s, {});
    found_lsd += common(a.injected, offline_local_sd_outliers(a.s, 4.0));
    for (std::size_t i = 0; i < a.s.t_s.size(); ++i) {
      const bool injected = a.injected.count(i) > 0, hit = on.count(i) > 0;
      if (injected) {
        ++inj, found += hit;
        if (!a.transient[i]) ++inj_steady, found_steady += hit;
      } else if (a.transient[i]) {
        ++clean_transient, fp_transient += hit;
      } else {
        ++clean_steady, fp_steady += hit;
      }
    }
  }
  std::cout << "[ measured ] athlete, seeds 1-5: injected found " << found << "/" << inj << " (off transients " << found_steady << "/"
            << inj_steady << "; the offline local 4-SD rule " << found_lsd << "/" << inj << "); clean flagged off transients "
            << fp_steady << "/" << clean_steady << ", on transients " << fp_transient << "/" << clean_transient << "\n";
  ASSERT_GE(inj_steady, 40u);
  EXPECT_GE(found_steady * 10, inj_steady * 9) << "at least 90 % off the transients";
  EXPECT_GE(found * 10, inj * 6) << "at least 60 % overall";
  EXPECT_LE(fp_steady * 100, clean_steady) << "at most 1 % of the clean breaths off the transients";
  EXPECT_LE(fp_transient * 100, clean_transient * 25) << "at most 25 % of the clean breaths on the transients";
}

}  // namespace
}  // namespace physiod::signal
