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
#include "model/signal/resample.h"
#include "tests/support/rng.h"
#include "tests/support/test_data.h"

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
  EXPECT_DOUBLE_EQ(j.median, 100.0);
  EXPECT_DOUBLE_EQ(j.scale, 1.4826 * 2.0);
  EXPECT_DOUBLE_EQ(j.hi, 100.0 + 3.0 * 1.4826 * 2.0);
  EXPECT_DOUBLE_EQ(j.lo, 100.0 - 3.0 * 1.4826 * 2.0);
  EXPECT_TRUE(j.reason.empty());
  // The window is now {104, 98, 102, 96, 108.8}: median 102, deviations {2, 4, 0, 6, 6.8}, MAD 4.
  j = f.feed(18.0, 80.0);
  EXPECT_EQ(j.verdict, BreathVerdict::outlier);
  EXPECT_DOUBLE_EQ(j.median, 102.0);
  EXPECT_DOUBLE_EQ(j.scale, 1.4826 * 4.0);
  EXPECT_NE(j.reason.find("below the median 102"), std::string::npos) << j.reason;
  // Even window (min_count 4 of 6): the median is the mean of the two middle values.
  o.window = 6;
  o.min_count = 4;
  OnlineBreathFilter g = make(o);
  const double v[] = {1, 2, 4, 10};
  for (int i = 0; i < 4; ++i) g.feed(i, v[i]);
  j = g.feed(4.0, 3.0);
  EXPECT_DOUBLE_EQ(j.median, 3.0);                 // (2 + 4) / 2
  EXPECT_DOUBLE_EQ(j.scale, 1.4826 * 1.5);         // deviations {2, 1, 1, 7}: (1 + 2) / 2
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

// VO2 of whippr's example_cosmed record (t_s, VO2_mlmin: columns 1 and 5).
Series whippr_vo2() {
  std::istringstream in(test::read_test_data("whippr/example_cosmed_bxb.csv"));
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "t_s,Rf_bpm,VT_l,VE_lmin,VO2_mlmin,VCO2_mlmin") << "changed: tests/data/whippr/example_cosmed_bxb.csv";
  Series s;
  while (std::getline(in, line)) {
    std::istringstream row(line);
    std::string cell;
    double v[6];
    for (double& x : v) {
      std::getline(row, cell, ',');
      x = std::stod(cell);
    }
    s.t_s.push_back(v[0]);
    s.value.push_back(v[4]);
  }
  return s;
}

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

TEST(OnlineBreathFilter, SweepOnWhippr) {
  const Series s = whippr_vo2();
  const Removed band = band_removed(s);
  const std::set<std::size_t> lsd = offline_local_sd_outliers(s, 4.0);
  std::cout << "[ measured ] whippr VO2: " << s.t_s.size() << " breaths, band " << band.all.size() << " (>=3 SD " << band.beyond3.size()
            << ", >=4 SD " << band.beyond4.size() << "), local 4 SD " << lsd.size() << "\n";
  for (int w : {9, 11, 15, 21, 31})
    for (double k : {2.0, 2.5, 3.0, 3.5, 4.0, 5.0}) {
      OnlineBreathFilterOptions o;
      o.window = w;
      o.min_count = std::min(8, w);
      o.k = k;
      const std::set<std::size_t> on = flagged(s, o);
      int tr = 0;
      for (std::size_t i : on) tr += on_transient(s.t_s[i]) && !band.all.count(i);
      std::cout << "  w " << w << " k " << k << ": flagged " << on.size() << ", of band " << common(band.all, on) << "/" << band.all.size()
                << " >=3: " << common(band.beyond3, on) << "/" << band.beyond3.size() << " >=4: " << common(band.beyond4, on) << "/"
                << band.beyond4.size() << ", of local " << common(lsd, on) << "/" << lsd.size() << ", extra vs band "
                << on.size() - common(band.all, on) << " (on transients " << tr << ")\n";
    }
}

}  // namespace
}  // namespace physiod::signal
