// Classical kinetics (model/kinetics) and the breath processing it uses (model/signal):
// Student t against closed forms and table values, the model's Jacobian against finite
// differences, Levenberg-Marquardt on noise-free and noisy synthetic transitions (the
// truth inside the 95 % intervals, and their coverage over 50 seeds), the baseline mean,
// prediction-band and local-SD cleaning of injected outliers at known indices, filters,
// bins, ensemble, mass normalisation and RER against hand-computed values, the whole
// pipeline on a synthetic square-wave record, and the failure statuses.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <numbers>
#include <set>

#include "model/kinetics/kinetics_analysis.h"
#include "model/numerics/levenberg_marquardt.h"
#include "model/kinetics/mono_exponential.h"
#include "model/kinetics/student_t.h"
#include "model/kinetics/transition_cleaning.h"
#include "model/signal/breath_cleaning.h"
#include "model/signal/ensemble.h"
#include "model/signal/filters.h"
#include "model/signal/gas_exchange.h"
#include "tests/support/rng.h"

namespace physiod::kinetics {
namespace {

using signal::Series;

// ---------------------------------------------------------------------------------------
// Synthetic breath-by-breath records.
//
// Random numbers: tests/support/rng.h (std::mt19937, the seed stated at each use).
using test::Rng;

// Truth: VO2 at rest 1000 ml/min, steps of amplitude 1500 ml/min with TD = 15 s and
// tau = 30 s, on- and off-kinetics alike (linear superposition of the step responses:
// y(t) = baseline + sum_k sign_k A h(t - t_k), h(t) = 1 - exp(-(t - TD)/tau) for t >= TD).
// Breaths every 2 to 4 s (uniform), the first in the first 3 s; noise N(0, 60^2) ml/min.
constexpr double kBaseline = 1000.0;
constexpr double kAmplitude = 1500.0;
constexpr double kTd = 15.0;
constexpr double kTau = 30.0;
constexpr double kNoiseSd = 60.0;

struct Step {
  double t_s;
  double sign;
};

double truth(double t, const std::vector<Step>& steps) {
  double y = kBaseline;
  for (const Step& s : steps)
    if (t - s.t_s >= kTd) y += s.sign * kAmplitude * (1.0 - std::exp(-(t - s.t_s - kTd) / kTau));
  return y;
}

Series breaths(std::uint32_t seed, double duration_s, const std::vector<Step>& steps, double noise_sd = kNoiseSd) {
  Rng rng(seed);
  Series s;
  for (double t = 3.0 * rng.uniform(); t <= duration_s; t += 2.0 + 2.0 * rng.uniform()) {
    s.t_s.push_back(t);
    s.value.push_back(truth(t, steps) + noise_sd * rng.normal());
  }
  return s;
}

// The square wave of whippr's example protocol: up at 360, 1080, 1800 s, down at 720, 1440 s.
const std::vector<Step> kSquareWave = {{360, 1}, {720, -1}, {1080, 1}, {1440, -1}, {1800, 1}};
const std::vector<double> kOnsets = {360, 1080, 1800};

// The breaths of one on-transition (step at 0) in [from, to] s.
void transition_points(const Series& s, double from, double to, std::vector<double>& t, std::vector<double>& y) {
  t.clear();
  y.clear();
  for (std::size_t i = 0; i < s.t_s.size(); ++i)
    if (s.t_s[i] >= from && s.t_s[i] <= to) {
      t.push_back(s.t_s[i]);
      y.push_back(s.value[i]);
    }
}

bool covers(const ParameterEstimate& e, double truth) { return e.lower <= truth && truth <= e.upper; }

// ---------------------------------------------------------------------------------------

TEST(StudentT, MatchesClosedFormsAndTables) {
  // df = 1 (Cauchy): the quantile is tan(pi (p - 1/2)); df = 2: (2p - 1) / sqrt(2 p (1 - p)).
  for (const double p : {0.6, 0.9, 0.975, 0.995, 0.9999}) {
    EXPECT_NEAR(*student_t_quantile(p, 1.0), std::tan(std::numbers::pi * (p - 0.5)), 1e-9 * std::tan(std::numbers::pi * (p - 0.5)));
    EXPECT_NEAR(*student_t_quantile(p, 2.0), (2 * p - 1) / std::sqrt(2 * p * (1 - p)), 1e-10);
    EXPECT_NEAR(*student_t_quantile(1.0 - p, 2.0), -(2 * p - 1) / std::sqrt(2 * p * (1 - p)), 1e-10);
  }
  for (const double t : {0.0, 0.3, 1.0, 7.0, 300.0}) EXPECT_NEAR(*student_t_upper_tail(t, 1.0), 0.5 - std::atan(t) / std::numbers::pi, 1e-13);
  // Table values (two-sided 95 %, 99 %, one-sided 95 %; NIST/SEMATECH e-Handbook table
  // 1.3.6.7.2 to its 3 decimals), here to 6 decimals as an independent 30-digit quadrature
  // of the density (mpmath) gives them.
  EXPECT_NEAR(*student_t_quantile(0.975, 10), 2.228139, 1e-6);
  EXPECT_NEAR(*student_t_quantile(0.975, 24), 2.063899, 1e-6);  // whippr's baseline: 25 bins
  EXPECT_NEAR(*student_t_quantile(0.975, 42), 2.018082, 1e-6);  // whippr's fit: 45 bins - 3
  EXPECT_NEAR(*student_t_quantile(0.995, 5), 4.032143, 1e-6);
  EXPECT_NEAR(*student_t_quantile(0.95, 30), 1.697261, 1e-6);
  EXPECT_NEAR(*student_t_quantile(0.975, 1e6), 1.959966, 1e-6);  // -> the normal's 1.959964
  EXPECT_NEAR(*student_t_quantile(0.975, 2.5), 3.574655, 1e-6);  // df need not be an integer
  // Round trip through the upper tail.
  for (const double df : {0.7, 3.0, 42.0, 500.0})
    for (const double p : {0.51, 0.8, 0.975, 0.999999}) EXPECT_NEAR(1.0 - *student_t_upper_tail(*student_t_quantile(p, df), df), p, 1e-12);
  // Whippr's baseline interval: 1026.24 +- 14.32 t(0.975, 24) = 996.68 to 1055.79.
  EXPECT_NEAR(1026.24 - 14.32 * *student_t_quantile(0.975, 24), 996.68, 0.01);
  EXPECT_FALSE(student_t_quantile(0.0, 3));
  EXPECT_FALSE(student_t_quantile(1.0, 3));
  EXPECT_FALSE(student_t_quantile(0.9, 0.0));
  EXPECT_FALSE(student_t_quantile(0.9, NAN));
  EXPECT_FALSE(student_t_upper_tail(NAN, 3));
}

TEST(MonoExponential, JacobianMatchesFiniteDifferences) {
  for (const bool hold : {true, false})
    for (const double a : {1500.0, -800.0}) {
      MonoExponential m{1000.0, a, 12.0, 25.0, hold};
      for (const double t : {-30.0, 5.0, 12.5, 20.0, 60.0, 240.0}) {
        if (hold && std::abs(t - m.td_s) < 1.0) continue;  // the kink at TD
        const Eigen::Vector3d g = m.gradient(t);
        const double h[3] = {1e-3, 1e-5, 1e-5};
        for (int k = 0; k < 3; ++k) {
          MonoExponential up = m, down = m;
          double* up_p[3] = {&up.amplitude, &up.td_s, &up.tau_s};
          double* down_p[3] = {&down.amplitude, &down.td_s, &down.tau_s};
          *up_p[k] += h[k];
          *down_p[k] -= h[k];
          const double fd = (up.at(t) - down.at(t)) / (2 * h[k]);
          EXPECT_NEAR(g(k), fd, 1e-6 * (1.0 + std::abs(fd))) << "hold " << hold << " A " << a << " t " << t << " k " << k;
        }
      }
    }
  // Before TD the piecewise form is the baseline, the continued one dips below it.
  EXPECT_EQ(MonoExponential({1000.0, 1500.0, 12.0, 25.0, true}).at(0.0), 1000.0);
  EXPECT_LT(MonoExponential({1000.0, 1500.0, 12.0, 25.0, false}).at(0.0), 1000.0);
}

TEST(MonoExponential, RecoversANoiseFreeTransitionExactly) {
  std::vector<double> t, y;
  for (double s = 20.0; s <= 240.0; s += 5.0) {
    t.push_back(s);
    y.push_back(truth(s, {{0.0, 1.0}}));
  }
  MonoExponentialOptions o;
  o.baseline = kBaseline;
  const MonoExponentialFit f = fit_mono_exponential(t, y, o);
  ASSERT_EQ(f.status, FitStatus::ok) << f.message;
  EXPECT_NEAR(f.amplitude.estimate, kAmplitude, 1e-6);
  EXPECT_NEAR(f.td_s.estimate, kTd, 1e-7);
  EXPECT_NEAR(f.tau_s.estimate, kTau, 1e-7);
  EXPECT_LT(f.residual_sd, 1e-6);
  EXPECT_EQ(f.df, 45 - 3);

  // An off-transition: the amplitude comes out negative.
  for (double& v : y) v = 2 * kBaseline - v;
  const MonoExponentialFit off = fit_mono_exponential(t, y, o);
  ASSERT_EQ(off.status, FitStatus::ok) << off.message;
  EXPECT_NEAR(off.amplitude.estimate, -kAmplitude, 1e-6);
  EXPECT_NEAR(off.tau_s.estimate, kTau, 1e-7);
}

TEST(LevenbergMarquardt, SolvesRosenbrockAsLeastSquares) {
  using namespace numerics;
  // r = (10 (x2 - x1^2), 1 - x1): the minimum is (1, 1) with r = 0, from the classic start.
  const ResidualFunction f = [](const Eigen::VectorXd& x, Eigen::VectorXd& r, Eigen::MatrixXd& j) {
    r.resize(2);
    j.resize(2, 2);
    r << 10 * (x(1) - x(0) * x(0)), 1 - x(0);
    j << -20 * x(0), 10, -1, 0;
    return true;
  };
  const LmResult r = levenberg_marquardt(f, Eigen::Vector2d(-1.2, 1.0));
  ASSERT_EQ(r.status, LmStatus::converged) << r.message;
  EXPECT_NEAR(r.x(0), 1.0, 1e-8);
  EXPECT_NEAR(r.x(1), 1.0, 1e-8);
  std::cout << "[ measured ] Rosenbrock from (-1.2, 1): " << r.iterations << " iterations\n";

  LmOptions one;
  one.max_iterations = 1;
  EXPECT_EQ(levenberg_marquardt(f, Eigen::Vector2d(-1.2, 1.0), one).status, LmStatus::max_iterations);
  const ResidualFunction outside = [](const Eigen::VectorXd&, Eigen::VectorXd&, Eigen::MatrixXd&) { return false; };
  EXPECT_EQ(levenberg_marquardt(outside, Eigen::Vector2d(0, 0)).status, LmStatus::bad_start);
}

// Seed 2, irregular breaths of one on-transition, the fit window 20 to 240 s after the
// step with the true baseline held: TD and tau inside their 95 % intervals. (Of seeds
// 1..50, 1, 11 and 17 put the truth outside an interval: see the coverage test below.)
TEST(MonoExponential, TruthInsideTheIntervalsOfANoisyTransition) {
  const Series s = breaths(2, 400, {{0.0, 1.0}});
  std::vector<double> t, y;
  transition_points(s, 20, 240, t, y);
  MonoExponentialOptions o;
  o.baseline = kBaseline;
  const MonoExponentialFit f = fit_mono_exponential(t, y, o);
  ASSERT_EQ(f.status, FitStatus::ok) << f.message;
  std::cout << "[ measured ] seed 2, " << f.n_points << " breaths: A " << f.amplitude.estimate << " [" << f.amplitude.lower
            << ", " << f.amplitude.upper << "], TD " << f.td_s.estimate << " [" << f.td_s.lower << ", " << f.td_s.upper
            << "], tau " << f.tau_s.estimate << " [" << f.tau_s.lower << ", " << f.tau_s.upper << "], residual SD "
            << f.residual_sd << " (truth " << kNoiseSd << ")\n";
  EXPECT_TRUE(covers(f.td_s, kTd));
  EXPECT_TRUE(covers(f.tau_s, kTau));
  EXPECT_TRUE(covers(f.amplitude, kAmplitude));
  EXPECT_NEAR(f.residual_sd, kNoiseSd, 0.15 * kNoiseSd);
  // The prediction band at a breath is wider than the noise quantile alone.
  EXPECT_GT(f.prediction_half_width(100.0), f.t_quantile * f.residual_sd);
}

// Seeds 1..50: how often the 95 % intervals of TD and tau hold the truth. Independent
// breath noise and the true baseline held, so the linearised intervals should cover about
// 95 % of the time; accepted: 85 to 100 %.
TEST(MonoExponential, IntervalCoverageOverFiftySeeds) {
  int td = 0, tau = 0, amp = 0, fitted = 0;
  for (std::uint32_t seed = 1; seed <= 50; ++seed) {
    const Series s = breaths(seed, 400, {{0.0, 1.0}});
    std::vector<double> t, y;
    transition_points(s, 20, 240, t, y);
    MonoExponentialOptions o;
    o.baseline = kBaseline;
    const MonoExponentialFit f = fit_mono_exponential(t, y, o);
    ASSERT_EQ(f.status, FitStatus::ok) << "seed " << seed << ": " << f.message;
    ++fitted;
    if (!covers(f.td_s, kTd) || !covers(f.tau_s, kTau)) std::cout << "[ measured ] seed " << seed << ": truth outside\n";
    td += covers(f.td_s, kTd);
    tau += covers(f.tau_s, kTau);
    amp += covers(f.amplitude, kAmplitude);
  }
  std::cout << "[ measured ] 95 % interval coverage over " << fitted << " seeds: TD " << 2 * td << " %, tau " << 2 * tau
            << " %, amplitude " << 2 * amp << " %\n";
  EXPECT_GE(td, 43);  // 85 % of 50 (42.5)
  EXPECT_GE(tau, 43);
  EXPECT_GE(amp, 43);
}

TEST(ConstantFit, MeanStandardErrorAndIntervalByHand) {
  // y = 1, 2, 3, 4: mean 2.5, sd sqrt(5/3), SE sd / 2, t(0.975, 3) = 3.182446.
  const ConstantFit f = fit_constant({1, 2, 3, 4});
  ASSERT_EQ(f.status, FitStatus::ok);
  const double sd = std::sqrt(5.0 / 3.0);
  EXPECT_DOUBLE_EQ(f.mean.estimate, 2.5);
  EXPECT_NEAR(f.residual_sd, sd, 1e-14);
  EXPECT_NEAR(f.mean.se, sd / 2, 1e-14);
  EXPECT_NEAR(f.mean.upper - f.mean.estimate, 3.182446 * sd / 2, 1e-5);
  EXPECT_NEAR(f.prediction_half_width, 3.182446 * sd * std::sqrt(1.25), 1e-5);
  EXPECT_EQ(f.df, 3);
  EXPECT_EQ(fit_constant({7}).status, FitStatus::too_few_points);
  EXPECT_EQ(fit_constant({1, NAN}).status, FitStatus::bad_input);
}

TEST(MonoExponential, FailuresAreStatuses) {
  MonoExponentialOptions o;
  o.baseline = 1000;
  // A flat record: no response, so TD and tau have no influence at the solution.
  const std::vector<double> t = {20, 25, 30, 35, 40, 45, 50}, flat(7, 1000.0);
  const MonoExponentialFit f = fit_mono_exponential(t, flat, o);
  EXPECT_TRUE(f.status == FitStatus::singular || f.status == FitStatus::not_converged) << to_string(f.status);
  EXPECT_FALSE(f.message.empty());
  EXPECT_EQ(fit_mono_exponential({1, 2, 3}, {1, 2, 3}, o).status, FitStatus::too_few_points);
  EXPECT_EQ(fit_mono_exponential({1, 2, 3, 4}, {1, 2, 3}, o).status, FitStatus::bad_input);
  EXPECT_EQ(fit_mono_exponential({1, 2, 3, 4}, {1, 2, INFINITY, 4}, o).status, FitStatus::bad_input);
  std::vector<double> ty, yy;
  for (double s = 20; s <= 240; s += 5) {
    ty.push_back(s);
    yy.push_back(truth(s, {{0.0, 1.0}}));
  }
  o.lm.max_iterations = 1;
  const MonoExponentialFit slow = fit_mono_exponential(ty, yy, o);
  EXPECT_EQ(slow.status, FitStatus::not_converged);
  EXPECT_NE(slow.message.find("did not converge"), std::string::npos) << slow.message;
}

// ---------------------------------------------------------------------------------------
// Cleaning.

// Outliers added to a synthetic record at known breath indices: every 23rd breath from
// the 7th, +-(10 to 15) noise SDs (alternating sign).
std::set<std::size_t> inject_outliers(Series& s) {
  std::set<std::size_t> at;
  for (std::size_t i = 7; i < s.value.size(); i += 23) {
    s.value[i] += (i % 2 == 0 ? 1.0 : -1.0) * (10.0 + 5.0 * static_cast<double>(i % 5) / 4.0) * kNoiseSd;
    at.insert(i);
  }
  return at;
}

TEST(BreathCleaning, LocalSdRemovesASpikeByHand) {
  // Ten breaths alternating 100 / 102 and a spike of 130 at index 5: the spike's neighbours
  // (5 either side) have mean 100.8 and SD 1.03, so 130 is ~28 SD out; every other breath is
  // within 3 SD of its neighbours (the spike raises their SD).
  Series s;
  for (int i = 0; i < 11; ++i) {
    s.t_s.push_back(3.0 * i);
    s.value.push_back(i == 5 ? 130.0 : (i % 2 == 0 ? 100.0 : 102.0));
  }
  const signal::Cleaned c = signal::clean_local_sd(s, {5, 3.0});
  ASSERT_EQ(c.status, signal::CleaningStatus::ok) << c.message;
  ASSERT_EQ(c.removed.size(), 1u);
  EXPECT_EQ(c.removed[0].index, 5u);
  EXPECT_DOUBLE_EQ(c.removed[0].t_s, 15.0);
  EXPECT_EQ(c.kept.t_s.size(), 10u);
  EXPECT_NE(c.removed[0].reason.find("3 SD"), std::string::npos) << c.removed[0].reason;
  EXPECT_EQ(signal::clean_local_sd(Series{{1, 2, 3}, {1, 2, 3}}).status, signal::CleaningStatus::too_few_breaths);
  EXPECT_EQ(signal::clean_local_sd(s, {0, 3.0}).status, signal::CleaningStatus::bad_input);
  EXPECT_EQ(signal::clean_local_sd(Series{{1, 1, 3, 4}, {1, 2, 3, 4}}).status, signal::CleaningStatus::bad_input);
}

TEST(BreathCleaning, LocalSdFindsInjectedOutliersInARecord) {
  Series s = breaths(7, 2160, kSquareWave);
  const std::set<std::size_t> injected = inject_outliers(s);
  const signal::Cleaned c = signal::clean_local_sd(s, {5, 4.0});
  ASSERT_EQ(c.status, signal::CleaningStatus::ok) << c.message;
  std::set<std::size_t> removed;
  for (const auto& r : c.removed) removed.insert(r.index);
  int clean_removed = 0, on_transient = 0;
  for (std::size_t i : removed) clean_removed += !injected.count(i);
  // On a steep transient (the first 60 s after a step) the neighbours span hundreds of
  // ml/min, their SD is large and the rule cannot see a 10-SD outlier: there it is only
  // counted. Elsewhere every injected outlier must go.
  const auto transient = [](double t) {
    return std::any_of(kSquareWave.begin(), kSquareWave.end(), [t](const Step& st) { return t >= st.t_s && t < st.t_s + 60.0; });
  };
  for (std::size_t i : injected) {
    if (transient(s.t_s[i])) {
      on_transient += !removed.count(i);
      continue;
    }
    EXPECT_TRUE(removed.count(i)) << "injected outlier " << i << " at " << s.t_s[i] << " s kept";
  }
  std::cout << "[ measured ] local mean +- 4 SD (seed 7): " << removed.size() << " removed of " << s.t_s.size()
            << " breaths, " << injected.size() << " injected (" << on_transient << " on transients kept), " << clean_removed
            << " clean ones removed\n";
  EXPECT_LE(clean_removed, static_cast<int>(s.t_s.size() / 100)) << "at most 1 % of the clean breaths";
}

TEST(TransitionCleaning, PredictionBandFindsInjectedOutliers) {
  Series s = breaths(11, 2160, kSquareWave);
  const std::set<std::size_t> injected = inject_outliers(s);
  for (const BaselineModel model : {BaselineModel::constant, BaselineModel::exponential}) {
    // Transition 1 (a constant baseline phase) and transition 2 (the recovery from the first).
    TransitionCleaningOptions o;
    o.onset_s = model == BaselineModel::constant ? 360.0 : 1080.0;
    o.baseline_model = model;
    const TransitionCleaning c = clean_transition(s, o);
    ASSERT_EQ(c.status, CleaningFitStatus::ok) << c.message;
    EXPECT_EQ(c.baseline_model, model) << c.note;
    std::set<std::size_t> removed;
    for (const auto& r : c.removed) removed.insert(r.index);
    int in_window = 0, clean_removed = 0;
    for (std::size_t i : injected)
      if (s.t_s[i] >= o.onset_s - 360 && s.t_s[i] <= o.onset_s + 360) {
        ++in_window;
        EXPECT_TRUE(removed.count(i)) << "injected outlier " << i << " at " << s.t_s[i] << " s kept";
      }
    for (std::size_t i : removed) clean_removed += !injected.count(i);
    const std::size_t n = c.n_baseline + c.n_transition;
    std::cout << "[ measured ] prediction band 0.95, onset " << o.onset_s << " s (" << to_string(model) << "): " << n
              << " breaths, " << in_window << " injected, " << removed.size() << " removed, " << clean_removed
              << " of them clean; transition fit TD " << c.transition_curve.td_s << " s, tau " << c.transition_curve.tau_s
              << " s\n";
    EXPECT_GE(in_window, 8);
    // A 95 % band removes about 5 % of clean breaths by design; accepted: up to 10 %.
    EXPECT_LE(clean_removed, static_cast<int>(n / 10));
    EXPECT_EQ(c.kept.t_s.size() + c.removed.size(), n);
    EXPECT_NEAR(c.transition_baseline, kBaseline, 3 * kNoiseSd);
  }
}

// ---------------------------------------------------------------------------------------
// Filters, bins, ensemble, normalisation, RER.

TEST(Filters, MedianAndMovingAverageByHand) {
  const std::vector<double> v = {1, 5, 2, 8, 3};
  const signal::Filtered m = signal::median_filter(v, 3);
  ASSERT_EQ(m.status, signal::FilterStatus::ok);
  EXPECT_EQ(m.value, (std::vector<double>{3, 2, 5, 3, 5.5}));  // ends: 2 samples, the mean of both
  const signal::Filtered a = signal::moving_average(v, 3);
  ASSERT_EQ(a.status, signal::FilterStatus::ok);
  const std::vector<double> want = {3, 8.0 / 3, 5, 13.0 / 3, 5.5};
  for (std::size_t i = 0; i < v.size(); ++i) EXPECT_DOUBLE_EQ(a.value[i], want[i]);
  EXPECT_EQ(signal::median_filter(v, 1).value, v);
  EXPECT_EQ(signal::median_filter(v, 5).value[2], 3.0);
  EXPECT_EQ(signal::median_filter(v, 4).status, signal::FilterStatus::bad_window);
  EXPECT_EQ(signal::moving_average({}, 3).status, signal::FilterStatus::empty);
  EXPECT_EQ(signal::moving_average({1, NAN}, 1).status, signal::FilterStatus::not_finite);
}

TEST(Filters, RollingAverageKeepsTheFullWindows) {
  const signal::Averaged r = signal::rolling_average(Series{{0, 1, 2, 3}, {1, 3, 5, 9}}, 2);
  ASSERT_EQ(r.status, signal::FilterStatus::ok);
  EXPECT_EQ(r.series.t_s, (std::vector<double>{0.5, 1.5, 2.5}));
  EXPECT_EQ(r.series.value, (std::vector<double>{2, 4, 7}));
  EXPECT_EQ(signal::rolling_average(Series{{0, 1}, {1, 3}}, 3).status, signal::FilterStatus::bad_window);
}

TEST(Filters, BinAveragesByHand) {
  Series s;
  for (int t = -3; t <= 6; ++t) {
    s.t_s.push_back(t);
    s.value.push_back(t);
  }
  // Ceiling: (-5, 0] -> {-3..0}, (0, 5] -> {1..5}, (5, 10] -> {6}.
  const signal::Averaged c = signal::bin_average(s, {5.0, 0.0, signal::BinRule::ceiling});
  ASSERT_EQ(c.status, signal::FilterStatus::ok);
  EXPECT_EQ(c.series.t_s, (std::vector<double>{0, 5, 10}));
  EXPECT_EQ(c.series.value, (std::vector<double>{-1.5, 3, 6}));
  EXPECT_EQ(c.count, (std::vector<std::size_t>{4, 5, 1}));
  // Nearest: [-7.5, -2.5) -> {-3}, [-2.5, 2.5] -> {-2..2}, (2.5, 7.5] -> {3..6}.
  const signal::Averaged n = signal::bin_average(s, {5.0, 0.0, signal::BinRule::nearest});
  EXPECT_EQ(n.series.t_s, (std::vector<double>{-5, 0, 5}));
  EXPECT_EQ(n.series.value, (std::vector<double>{-3, 0, 4.5}));
  // Ties go to the even bin: 2.5 / 5 = 0.5 -> 0, 7.5 / 5 = 1.5 -> 2, 12.5 / 5 = 2.5 -> 2.
  const signal::Averaged ties = signal::bin_average(Series{{2.5, 7.5, 12.5}, {1, 2, 4}}, {5.0, 0.0, signal::BinRule::nearest});
  EXPECT_EQ(ties.series.t_s, (std::vector<double>{0, 10}));
  EXPECT_EQ(ties.series.value, (std::vector<double>{1, 3}));
  // An origin: bins labelled 100 + 10 k.
  const signal::Averaged o = signal::bin_average(Series{{101, 104, 109}, {1, 2, 3}}, {10.0, 100.0, signal::BinRule::ceiling});
  EXPECT_EQ(o.series.t_s, (std::vector<double>{110}));
  EXPECT_EQ(o.series.value, (std::vector<double>{2}));
  EXPECT_EQ(signal::bin_average(s, {0.0, 0.0, signal::BinRule::ceiling}).status, signal::FilterStatus::bad_window);
  EXPECT_EQ(signal::bin_average(Series{{1, 1}, {1, 2}}).status, signal::FilterStatus::not_finite);
}

TEST(Ensemble, InterpolatesEachTransitionFromItsOnsetAndAverages) {
  // a: onset 100, breaths at 100, 102, 104 (0, 2, 4) -> 0, 1, 2, 3, 4 on 100..104.
  // b: onset 200, breaths at 200.5, 202.5 (10, 20) -> 10 (held), 12.5, 17.5, 20, 20 (held).
  const std::vector<Series> tr = {{{100, 102, 104}, {0, 2, 4}}, {{200.5, 202.5}, {10, 20}}};
  const signal::Ensemble e = signal::ensemble_average(tr, {100, 200}, {0.0, 4.0, 1.0});
  ASSERT_EQ(e.status, signal::EnsembleStatus::ok) << e.message;
  EXPECT_EQ(e.average.t_s, (std::vector<double>{0, 1, 2, 3, 4}));
  EXPECT_EQ(e.average.value, (std::vector<double>{5, 6.75, 9.75, 11.5, 12}));
  EXPECT_EQ(e.each[1], (std::vector<double>{10, 12.5, 17.5, 20, 20}));
  EXPECT_EQ(signal::ensemble_average({}, {}).status, signal::EnsembleStatus::no_transitions);
  EXPECT_EQ(signal::ensemble_average(tr, {100}).status, signal::EnsembleStatus::bad_options);
  EXPECT_EQ(signal::ensemble_average(tr, {100, 200}, {4.0, 0.0, 1.0}).status, signal::EnsembleStatus::bad_options);
}

TEST(GasExchange, PerKgAndRer) {
  const signal::Derived kg = signal::per_kg(Series{{1, 2}, {1500, 3000}}, 75.0);
  ASSERT_EQ(kg.status, signal::GasStatus::ok);
  EXPECT_EQ(kg.series.value, (std::vector<double>{20, 40}));
  EXPECT_EQ(signal::per_kg(Series{{1}, {1500}}, 0.0).status, signal::GasStatus::bad_mass);
  const signal::Derived rer = signal::respiratory_exchange_ratio(Series{{1, 2, 3}, {800, 900, 1000}}, Series{{1, 3, 4}, {1000, 1250, 1}});
  ASSERT_EQ(rer.status, signal::GasStatus::ok) << rer.message;
  EXPECT_EQ(rer.series.t_s, (std::vector<double>{1, 3}));
  EXPECT_EQ(rer.series.value, (std::vector<double>{0.8, 0.8}));
  EXPECT_EQ(signal::respiratory_exchange_ratio(Series{{1}, {800}}, Series{{2}, {1000}}).status, signal::GasStatus::no_common_breaths);
  EXPECT_EQ(signal::respiratory_exchange_ratio(Series{{1}, {800}}, Series{{1}, {0}}).status, signal::GasStatus::non_positive_vo2);
}

// ---------------------------------------------------------------------------------------
// The whole pipeline on a synthetic square wave with injected outliers.

TEST(KineticsAnalysis, RecoversTdAndTauOfASyntheticSquareWave) {
  Series s = breaths(3, 2160, kSquareWave);
  const std::set<std::size_t> injected = inject_outliers(s);
  KineticsOptions o;
  o.onsets_s = kOnsets;
  const KineticsAnalysis a = analyse_kinetics(s, o);
  ASSERT_EQ(a.status, KineticsStatus::ok) << a.message;
  ASSERT_EQ(a.transitions.size(), 3u);
  EXPECT_EQ(a.transitions[0].baseline_model, BaselineModel::constant);
  EXPECT_EQ(a.transitions[1].baseline_model, BaselineModel::exponential);
  EXPECT_EQ(a.transitions[2].baseline_model, BaselineModel::exponential);
  std::set<std::size_t> removed;
  for (const auto& t : a.transitions)
    for (const auto& r : t.removed) removed.insert(r.index);
  for (std::size_t i : injected) EXPECT_TRUE(removed.count(i)) << "injected outlier " << i << " at " << s.t_s[i] << " s kept";
  const MonoExponentialFit& f = a.fit;
  std::cout << "[ measured ] synthetic square wave (seed 3): removed " << a.transitions[0].removed.size() << "/"
            << a.transitions[1].removed.size() << "/" << a.transitions[2].removed.size() << ", baseline "
            << a.baseline.mean.estimate << " [" << a.baseline.mean.lower << ", " << a.baseline.mean.upper << "], A "
            << f.amplitude.estimate << " [" << f.amplitude.lower << ", " << f.amplitude.upper << "], TD " << f.td_s.estimate
            << " [" << f.td_s.lower << ", " << f.td_s.upper << "], tau " << f.tau_s.estimate << " [" << f.tau_s.lower << ", "
            << f.tau_s.upper << "], residual SD " << f.residual_sd << " on " << f.df << " df\n";
  EXPECT_EQ(a.baseline.n_points, 25);
  EXPECT_EQ(f.n_points, 45);
  EXPECT_EQ(a.ensemble.t_s.size(), 721u);
  EXPECT_TRUE(covers(f.td_s, kTd));
  EXPECT_TRUE(covers(f.tau_s, kTau));
  EXPECT_TRUE(covers(a.baseline.mean, kBaseline));
  EXPECT_NEAR(f.amplitude.estimate, kAmplitude, 0.03 * kAmplitude);
}

// Over seeds 1..50 of the whole pipeline: the intervals see the noise left after the
// ensemble and the bins, but neighbouring bins share interpolated breaths (their errors
// are correlated) and the baseline is held at its estimate, so coverage can fall below
// the nominal 95 %. Printed, and bounded below at 80 %. The same records with whippr
// 0.1.4's end-labelled bins ((t - 5, t] labelled t): the mean TD comes out late by about
// (5 - 1) / 2 = 2 s (accepted: 1.5 to 2.5 s), the centred bins' within 0.5 s of the truth.
TEST(KineticsAnalysis, PipelineIntervalCoverageOverFiftySeeds) {
  int td = 0, tau = 0;
  double td_nearest = 0.0, td_ceiling = 0.0;
  for (std::uint32_t seed = 1; seed <= 50; ++seed) {
    Series s = breaths(seed, 2160, kSquareWave);
    inject_outliers(s);
    KineticsOptions o;
    o.onsets_s = kOnsets;
    const KineticsAnalysis a = analyse_kinetics(s, o);
    ASSERT_EQ(a.status, KineticsStatus::ok) << "seed " << seed << ": " << a.message;
    td += covers(a.fit.td_s, kTd);
    tau += covers(a.fit.tau_s, kTau);
    td_nearest += a.fit.td_s.estimate / 50.0;
    o.bin_rule = signal::BinRule::ceiling;
    const KineticsAnalysis c = analyse_kinetics(s, o);
    ASSERT_EQ(c.status, KineticsStatus::ok) << "seed " << seed << ": " << c.message;
    td_ceiling += c.fit.td_s.estimate / 50.0;
  }
  std::cout << "[ measured ] pipeline 95 % interval coverage over 50 seeds: TD " << 2 * td << " %, tau " << 2 * tau
            << " %; mean TD " << td_nearest << " s with centred bins, " << td_ceiling << " s with end-labelled bins (truth "
            << kTd << " s)\n";
  EXPECT_GE(td, 40);
  EXPECT_GE(tau, 40);
  EXPECT_NEAR(td_nearest, kTd, 0.5);
  EXPECT_NEAR(td_ceiling - kTd, 2.0, 0.5);
}

TEST(KineticsAnalysis, BadOptionsAndRecordsAreStatuses) {
  const Series s = breaths(5, 2160, kSquareWave);
  KineticsOptions o;
  o.onsets_s = kOnsets;
  const auto status = [&](const KineticsOptions& x) { return analyse_kinetics(s, x).status; };
  KineticsOptions past = o;
  past.onsets_s = {360, 1080, 1900};
  const KineticsAnalysis a = analyse_kinetics(s, past);
  EXPECT_EQ(a.status, KineticsStatus::outside_record);
  EXPECT_NE(a.message.find("transition 3 (onset 1900 s) runs to 2260 s, past the end of the record"), std::string::npos)
      << a.message;
  KineticsOptions early = o;
  early.onsets_s = {200};
  EXPECT_EQ(status(early), KineticsStatus::outside_record);
  KineticsOptions bad = o;
  bad.onsets_s = {1080, 360};
  EXPECT_EQ(status(bad), KineticsStatus::bad_options);
  EXPECT_EQ(check_kinetics_options(bad), "the onsets must increase");
  bad = o;
  bad.fit_window_s = 400;
  EXPECT_EQ(status(bad), KineticsStatus::bad_options);
  bad = o;
  bad.baseline_s = 500;
  EXPECT_EQ(status(bad), KineticsStatus::bad_options);
  bad = o;
  bad.baseline_models = {BaselineModel::constant};
  EXPECT_EQ(status(bad), KineticsStatus::bad_options);
  bad = o;
  bad.onsets_s.clear();
  EXPECT_EQ(status(bad), KineticsStatus::bad_options);
  EXPECT_EQ(analyse_kinetics(Series{}, o).status, KineticsStatus::bad_series);

  // A flat record (no response): the transition fits of the cleaning cannot identify TD
  // and tau; without cleaning, the final fit cannot.
  Series flat = s;
  std::fill(flat.value.begin(), flat.value.end(), 1000.0);
  EXPECT_EQ(analyse_kinetics(flat, o).status, KineticsStatus::cleaning_failed);
  KineticsOptions raw = o;
  raw.cleaning = CleaningMethod::none;
  const KineticsAnalysis f = analyse_kinetics(flat, raw);
  EXPECT_EQ(f.status, KineticsStatus::fit_failed);
  EXPECT_NE(f.message.find("mono-exponential fit failed"), std::string::npos) << f.message;
}

}  // namespace
}  // namespace physiod::kinetics
