// Live FIR identification (model/identification/live.h): the Givens-updated forgotten
// factor against a batch compress(), the live estimate against fit_fir, convergence and
// tracking on a simulated first-order system, the step safeguard, and refused options.
//
// Random numbers: std::mt19937_64 (its output sequence is fixed by the standard) turned
// into uniforms and Box-Muller normals here, so the data are the same with any standard
// library. Seeds are stated in each test.
#include "tests/support/rng.h"
#include "model/identification/live.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "model/identification/fir.h"
#include "model/identification/kernel.h"
#include "model/identification/marginal_likelihood.h"
#include "model/identification/regression.h"
#include "model/identification/tuning.h"

namespace physiod::identification {
namespace {

using Rng = test::Rng64;

// A phase-like input: `rest` samples at 0, then levels 0/1/2, each held 30..90 s, every
// change to one of the two other levels.
Eigen::VectorXd phase_input(int N, int rest, Rng& rng) {
  Eigen::VectorXd u = Eigen::VectorXd::Zero(N);
  int level = 0, t = rest;
  while (t < N) {
    level = (level + rng.integer(1, 2)) % 3;
    const int len = rng.integer(30, 90);
    for (int k = t; k < std::min(N, t + len); ++k) u(k) = level;
    t += len;
  }
  return u;
}

// First-order system K_t / (tau s + 1) under a zero-order-hold input, 1-s samples:
// x(t+1) = a x(t) + K_t (1 - a) u(t), a = exp(-1/tau), so y(t) = sum_k g(k) u(t-k),
// g(k) = K (1 - a) a^(k-1) (gain K, truncated to n lags: K (1 - a^n)). Output offset y0,
// white noise with variance var(x) / snr (snr as a variance ratio).
struct Simulated {
  Eigen::VectorXd u, y;
};
Simulated first_order(const Eigen::VectorXd& u, const std::vector<double>& gain, double tau_s, double y0,
                      double snr, Rng& rng) {
  const Eigen::Index N = u.size();
  const double a = std::exp(-1.0 / tau_s);
  Eigen::VectorXd x(N);
  double s = 0.0;
  for (Eigen::Index t = 0; t < N; ++t) {
    x(t) = s;
    s = a * s + gain[static_cast<std::size_t>(t)] * (1.0 - a) * u(t);
  }
  const double var = (x.array() - x.mean()).square().mean();
  const double sd = std::sqrt(var / snr);
  Simulated out{u, x};
  for (Eigen::Index t = 0; t < N; ++t) out.y(t) += y0 + sd * rng.normal();
  return out;
}

// Batch reference of the live factor after the first T samples: baseline = mean of the
// first K, regressor of the baseline-subtracted input, row t weighted sqrt(f^(T-1-t)),
// row weights of `drop` rows zero (missing outputs); one Householder QR (regression.h).
// With sliding > 0 the weights are those of a sliding window of that many sample times
// instead: 1 for t >= T - sliding, 0 before (f unused).
double row_weight2(double f, int sliding, int T, int t) {
  if (sliding > 0) return t >= T - sliding ? 1.0 : 0.0;
  return std::pow(f, T - 1 - t);
}

QrData forgotten_batch(const Eigen::VectorXd& u_all, const Eigen::VectorXd& y_all, int n, double f, int K,
                       Prewindow pre, int T, const std::vector<int>& drop = {}, int sliding = 0) {
  Eigen::VectorXd u = u_all.head(T), y = y_all.head(T);
  const double bu = u.head(K).mean(), by = y.head(K).mean();
  u.array() -= bu;
  y.array() -= by;
  Eigen::MatrixXd Phi = fir_regressor(u, n, pre);
  double n_eff = 0.0;
  for (int t = 0; t < T; ++t) {
    double w2 = row_weight2(f, sliding, T, t);
    for (int d : drop)
      if (d == t) w2 = 0.0;
    const double w = std::sqrt(w2);
    Phi.row(t) *= w;
    y(t) *= w;
    n_eff += w2;
  }
  return compress(Phi, y, n_eff);
}

// The same in constant-offset mode: raw u and y (no baseline), the regressor of the raw
// input, the row weights w_t = f^(T-1-t), and the weighted means of every column of
// [Phi Y] projected out before the weighting: W^1/2 ([Phi Y] - 1 m^T), m = the weighted
// means, is (I - q0 q0^T) W^1/2 [Phi Y] with q0 = W^1/2 1 / |W^1/2 1|, whose QR factor is
// the trailing block of the factor of W^1/2 [1 Phi Y]; n_samples sum w - 1.
QrData forgotten_batch_constant(const Eigen::VectorXd& u_all, const Eigen::VectorXd& y_all, int n, double f,
                                Prewindow pre, int T, int sliding = 0) {
  Eigen::VectorXd y = y_all.head(T);
  Eigen::MatrixXd Phi = fir_regressor(u_all.head(T), n, pre);
  Eigen::VectorXd w(T);
  for (int t = 0; t < T; ++t) w(t) = row_weight2(f, sliding, T, t);
  const double sw = w.sum();
  const Eigen::RowVectorXd phi_mean = (w.transpose() * Phi) / sw;
  const double y_mean = w.dot(y) / sw;
  Phi.rowwise() -= phi_mean;
  y.array() -= y_mean;
  for (int t = 0; t < T; ++t) {
    Phi.row(t) *= std::sqrt(w(t));
    y(t) *= std::sqrt(w(t));
  }
  return compress(Phi, y, sw - 1.0);
}

// A response not linear in the phase code: output levels 300, 800 and 2000 for codes 0,
// 1, 2 (steps of 500 and 1200 per unit), a first-order response (tau) to the level at
// unit gain, output noise at SNR 20 (variance ratio). rest_before samples of code 0,
// then codes 2 and 1 alternating, each held 30 to 90 s, then rest_after of code 0.
constexpr double kNonlinearLevels[3] = {300.0, 800.0, 2000.0};
struct NonlinearRecord {
  Eigen::VectorXd code;
  Simulated sim;
};
NonlinearRecord nonlinear_record(int N, int rest_before, int rest_after, double tau_s, Rng& rng) {
  Eigen::VectorXd code = Eigen::VectorXd::Zero(N);
  for (int t = rest_before, c = 2; t < N - rest_after; c = 3 - c) {
    const int len = rng.integer(30, 90);
    for (int k = t; k < std::min(N - rest_after, t + len); ++k) code(k) = c;
    t += len;
  }
  Eigen::VectorXd level(N);
  for (int t = 0; t < N; ++t) level(t) = kNonlinearLevels[static_cast<int>(code(t))];
  // Its output offset is 0 (the levels carry it).
  Simulated sim = first_order(level, std::vector<double>(N, 1.0), tau_s, 0.0, 20.0, rng);
  return {std::move(code), std::move(sim)};
}

double rel(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) { return (a - b).norm() / b.norm(); }

// Relative differences of R1^T R1, R1^T r2 and r3^2 (the factor is unique up to row signs
// when R1 is nonsingular). With rank(R1) < n (fewer rows than n, or constant stretches of
// input) only R^T R is unique: r3 is then no least-squares residual, and the comparable
// figure is the Gram matrix's corner |Y|^2 = |r2|^2 + r3^2 (every figure of
// marginal_likelihood.h depends on R^T R alone).
struct FactorDiff {
  double gram = 0.0, cross = 0.0, resid = 0.0;
};
FactorDiff factor_diff(const QrData& a, const QrData& b, bool full_rank = true) {
  const Eigen::MatrixXd A1 = a.R1.transpose() * a.R1, B1 = b.R1.transpose() * b.R1;
  const Eigen::VectorXd A2 = a.R1.transpose() * a.r2, B2 = b.R1.transpose() * b.r2;
  const double ea = full_rank ? a.r3 * a.r3 : a.r2.squaredNorm() + a.r3 * a.r3;
  const double eb = full_rank ? b.r3 * b.r3 : b.r2.squaredNorm() + b.r3 * b.r3;
  return {rel(A1, B1), rel(A2, B2), std::abs(ea - eb) / eb};
}

LiveFir make(const LiveFirOptions& o) {
  LiveFirCreated c = LiveFir::create(o);
  EXPECT_TRUE(c.estimator.has_value()) << c.message;
  return std::move(*c.estimator);
}

TEST(LiveFir, GivensFactorEqualsBatchCompressOfForgottenData) {
  // Seed 11: u normal, y from a random decaying FIR plus noise and an offset; n = 20,
  // W = 50 (f = 0.98), K = 10. Checked at T = K (the buffered baseline rows just rotated
  // in), mid-stream and at the end, for both prewindows.
  const int n = 20, K = 10, N = 400;
  Rng rng(11);
  Eigen::VectorXd u(N), y(N), g(n);
  for (int k = 0; k < n; ++k) g(k) = std::pow(0.8, k) * rng.normal();
  for (int t = 0; t < N; ++t) u(t) = 3.0 + rng.normal();
  const Eigen::MatrixXd Phi = fir_regressor(u, n, Prewindow::hold);
  y = (Phi * g).array() + 50.0;
  for (int t = 0; t < N; ++t) y(t) += 0.3 * rng.normal();

  for (Prewindow pre : {Prewindow::hold, Prewindow::zero}) {
    LiveFirOptions o;
    o.order = n;
    o.window_samples = 50.0;
    o.baseline_samples = K;
    o.prewindow = pre;
    o.tune.tuning = Tuning::fixed;  // the factor does not depend on the tuning
    LiveFir live = make(o);
    for (int t = 0; t < N; ++t) {
      live.feed(u(t), y(t));
      const int T = t + 1;
      if (T != K && T != 137 && T != N) continue;
      const QrData a = live.qr_data();
      const QrData b = forgotten_batch(u, y, n, live.forgetting(), K, pre, T);
      const FactorDiff diff = factor_diff(a, b, T > n);
      EXPECT_LT(diff.gram, 1e-9) << "T = " << T;
      EXPECT_LT(diff.cross, 1e-9) << "T = " << T;
      EXPECT_LT(diff.resid, 1e-9) << "T = " << T;
      EXPECT_NEAR(a.n_samples, b.n_samples, 1e-12 * b.n_samples);
      EXPECT_TRUE(a.R1.isUpperTriangular(0.0));
      if (T == N)
        std::printf("[ measured ] factor at T = %d (%s): gram %.2e, cross %.2e, r3^2 %.2e\n", T,
                    pre == Prewindow::hold ? "hold" : "zero", diff.gram, diff.cross, diff.resid);
    }
    EXPECT_NEAR(live.qr_data().n_samples, 50.0 * (1.0 - std::pow(0.98, N)), 1e-9);
  }
}

TEST(LiveFir, MissingSamplesMatchTheBatchFactorWithThoseRowsAbsent) {
  // Seed 12. A missing output (NaN) leaves its row out (weight 0) but the input enters the
  // regressor; a missing input holds the previous one (zero-order hold).
  const int n = 15, K = 8, N = 200;
  Rng rng(12);
  Eigen::VectorXd u(N), y(N);
  for (int t = 0; t < N; ++t) u(t) = rng.normal(), y(t) = rng.normal();
  LiveFirOptions o;
  o.order = n;
  o.window_samples = 40.0;
  o.baseline_samples = K;
  o.tune.tuning = Tuning::fixed;
  LiveFir live = make(o);
  const std::vector<int> no_output{30, 31, 77, 150};
  const int no_input = 90;
  Eigen::VectorXd u_held = u;
  u_held(no_input) = u_held(no_input - 1);
  for (int t = 0; t < N; ++t) {
    const bool miss_y = std::find(no_output.begin(), no_output.end(), t) != no_output.end();
    const FeedStatus s = live.feed(t == no_input ? std::nan("") : u(t), miss_y ? std::nan("") : y(t));
    EXPECT_EQ(s, miss_y ? FeedStatus::output_missing : t == no_input ? FeedStatus::input_held : FeedStatus::used);
  }
  const QrData a = live.qr_data();
  const QrData b = forgotten_batch(u_held, y, n, live.forgetting(), K, Prewindow::hold, N, no_output);
  const FactorDiff diff = factor_diff(a, b);
  EXPECT_LT(diff.gram, 1e-9);
  EXPECT_LT(diff.cross, 1e-9);
  EXPECT_LT(diff.resid, 1e-9);
  EXPECT_NEAR(a.n_samples, b.n_samples, 1e-12 * b.n_samples);
  EXPECT_EQ(live.counters().samples_used, N - static_cast<long>(no_output.size()));
  EXPECT_EQ(live.counters().outputs_missing, 4);
  EXPECT_EQ(live.counters().inputs_held, 1);
  // During the baseline a non-finite sample is refused (it would bias the baseline).
  LiveFir fresh = make(o);
  EXPECT_EQ(fresh.feed(std::nan(""), 1.0), FeedStatus::refused);
  EXPECT_EQ(fresh.counters().samples_refused, 1);
  EXPECT_EQ(fresh.counters().samples_fed, 1);
}

TEST(LiveFir, SlidingWindowFactorEqualsTheBatchFactorOfTheLastWRows) {
  // Seed 13: u normal, y from a random decaying FIR plus noise and an offset; n = 15,
  // W = 40 sliding, K = 10; every 7th output missing (a slot without a row). Checked while
  // the window fills, just after it is full, between and after the exact rebuilds (every
  // W samples), for both offsets: the factor is the batch factor of the rows of the last W
  // sample times, with the regressor of the whole record (the inputs before the window
  // still fill its lags).
  const int n = 15, K = 10, N = 400, W = 40;
  Rng rng(13);
  Eigen::VectorXd u(N), y(N), g(n);
  for (int k = 0; k < n; ++k) g(k) = std::pow(0.8, k) * rng.normal();
  for (int t = 0; t < N; ++t) u(t) = 3.0 + rng.normal();
  const Eigen::MatrixXd Phi = fir_regressor(u, n, Prewindow::hold);
  for (int t = 0; t < N; ++t) y(t) = 5.0 + Phi.row(t).dot(g) + 0.3 * rng.normal();
  std::vector<int> missing;
  for (int t = K + 3; t < N; t += 7) missing.push_back(t);
  for (OffsetMode offset : {OffsetMode::baseline, OffsetMode::constant}) {
    LiveFirOptions o;
    o.order = n;
    o.window_samples = W;
    o.window = LiveWindow::sliding;
    o.offset = offset;
    o.baseline_samples = K;
    o.tune.tuning = Tuning::fixed;
    LiveFir live = make(o);
    EXPECT_EQ(live.forgetting(), 1.0);
    double worst = 0.0;
    for (int T = 1; T <= N; ++T) {
      const bool miss = std::find(missing.begin(), missing.end(), T - 1) != missing.end();
      live.feed(u(T - 1), miss ? std::numeric_limits<double>::quiet_NaN() : y(T - 1));
      if (T < K + 1 || !(T == K + 5 || T == W || T == W + 1 || T % 37 == 0 || T == N)) continue;
      std::vector<int> drop;
      for (int d : missing)
        if (d < T) drop.push_back(d);
      QrData b;
      if (offset == OffsetMode::constant) {
        // forgotten_batch_constant's reference with the missing outputs' rows at weight 0.
        Eigen::MatrixXd P = fir_regressor(u.head(T), n, Prewindow::hold);
        Eigen::VectorXd yy = y.head(T), w(T);
        for (int t = 0; t < T; ++t) w(t) = row_weight2(1.0, W, T, t);
        for (int d : drop) w(d) = 0.0;
        const double sw = w.sum();
        const Eigen::RowVectorXd pm = (w.transpose() * P) / sw;
        const double ym = w.dot(yy) / sw;
        P.rowwise() -= pm;
        yy.array() -= ym;
        for (int t = 0; t < T; ++t) P.row(t) *= std::sqrt(w(t)), yy(t) *= std::sqrt(w(t));
        b = compress(P, yy, sw - 1.0);
      } else {
        b = forgotten_batch(u, y, n, 1.0, K, Prewindow::hold, T, drop, W);
      }
      const QrData a = live.qr_data();
      ASSERT_NEAR(a.n_samples, b.n_samples, 1e-9) << "T = " << T;
      const FactorDiff diff = factor_diff(a, b, T >= W);
      worst = std::max({worst, diff.gram, diff.cross, diff.resid});
      EXPECT_LT(diff.gram, 1e-10) << "T = " << T;
      EXPECT_LT(diff.cross, 1e-10) << "T = " << T;
      EXPECT_LT(diff.resid, 1e-8) << "T = " << T;
    }
    const LiveCounters& c = live.counters();
    std::printf("[ measured ] sliding factor (%s): worst relative difference %.1e; %ld rows removed, %ld rebuilds\n",
                std::string(to_string(offset)).c_str(), worst, c.rows_removed, c.factor_rebuilds);
    EXPECT_GT(c.rows_removed, 300);
    EXPECT_GE(c.factor_rebuilds, N / W - 1);
  }
}

TEST(LiveFir, WithoutForgettingAndFixedHyperparametersThetaEqualsBatchFit) {
  // Seed 21: the first-order system (gain 10, tau 20 s) on a phase-like input, SNR 10,
  // N = 800, n = 50, K = 60, SS kernel lambda = 0.95, c = 1, sigma^2 = 4 fixed.
  const int n = 50, K = 60, N = 800;
  Rng rng(21);
  const Eigen::VectorXd u0 = phase_input(N, K, rng);
  const Simulated s = first_order(u0, std::vector<double>(N, 10.0), 20.0, 300.0, 10.0, rng);

  FirOptions bo;
  bo.kernel = KernelKind::ss;
  bo.order = n;
  bo.tune.tuning = Tuning::fixed;
  bo.kernel_params = {1.0, 0.95, 0.0};
  bo.sigma2 = 4.0;
  bo.baseline_samples = K;
  const FirModel batch = fit_fir(s.u, s.y, bo);
  ASSERT_NE(batch.status, FitStatus::failed) << batch.message;
  // The same from evaluate() on the batch compress(), as a second reference.
  const QrData d = forgotten_batch(s.u, s.y, n, 1.0, K, Prewindow::hold, N);
  const Evaluation e = evaluate(d, KernelKind::ss, bo.kernel_params, 4.0);
  ASSERT_LT(rel(batch.impulse_response, e.theta), 1e-10);

  for (double W : {std::numeric_limits<double>::infinity(), 1e12, 1e9}) {
    LiveFirOptions o;
    o.kernel = KernelKind::ss;
    o.order = n;
    o.window_samples = W;
    o.baseline_samples = K;
    o.tune.tuning = Tuning::fixed;
    o.kernel_params = bo.kernel_params;
    o.sigma2 = 4.0;
    LiveFir live = make(o);
    for (int t = 0; t < N; ++t) live.feed(s.u(t), s.y(t));
    ASSERT_EQ(live.state(), LiveState::tracking);
    const LiveEstimate est = live.snapshot(true);
    ASSERT_TRUE(est.available) << est.message;
    const double r = rel(est.theta, batch.impulse_response);
    std::printf("[ measured ] W = %g: |theta_live - theta_batch| / |theta_batch| = %.2e, gain %.10f vs %.10f\n", W,
                r, est.gain, batch.gain);
    // W = 1e9 leaves row weights 1 - f^(N-t) up to N / W = 8e-7 from 1: a real, if tiny,
    // difference from the unweighted batch, so only the bound that implies is asserted.
    EXPECT_LT(r, W > 1e10 ? 1e-8 : 1e-5) << "W = " << W;
    if (W > 1e10) {
      EXPECT_NEAR(est.gain, batch.gain, 1e-8 * std::abs(batch.gain));
      EXPECT_NEAR(est.neg2_log_marglik, batch.neg2_log_marglik, 1e-8 * std::abs(batch.neg2_log_marglik));
      EXPECT_LT(rel(est.theta_sd, batch.impulse_response_sd), 1e-7);
      EXPECT_NEAR(est.dof, batch.dof, 1e-7 * batch.dof);
      const FirModel m = live.fir_model(true);
      EXPECT_EQ(m.status, FitStatus::ok) << m.message;
      EXPECT_NEAR(m.baseline_input, batch.baseline_input, 1e-12);
      EXPECT_NEAR(m.baseline_output, batch.baseline_output, 1e-9);
      EXPECT_EQ(m.time_index_s, batch.time_index_s);
      EXPECT_EQ(m.n_samples, N);
      // The forgotten fit figure equals eq. 4.12 on the record when nothing is forgotten.
      EXPECT_NEAR(m.fit, batch.fit, 1e-9);
    }
  }
}

TEST(LiveFir, GainConvergesToTheBatchEstimateOnStationaryData) {
  // Seed 31: gain 10, tau 20 s, phase-like input (levels 0/1/2, 30..90 s each) after 60 s
  // of rest, output offset 300, SNR 10 (variance ratio), N = 3600, n = 100, SS kernel, ML
  // with least-squares sigma^2. The truncated true gain is 10 (1 - exp(-100/20)) = 9.933.
  const int n = 100, K = 60, N = 3600;
  Rng rng(31);
  const Eigen::VectorXd u0 = phase_input(N, K, rng);
  const Simulated s = first_order(u0, std::vector<double>(N, 10.0), 20.0, 300.0, 10.0, rng);
  const double true_gain = 10.0 * (1.0 - std::exp(-100.0 / 20.0));

  FirOptions bo;
  bo.order = n;
  bo.baseline_samples = K;
  const FirModel batch = fit_fir(s.u, s.y, bo);
  ASSERT_NE(batch.status, FitStatus::failed) << batch.message;

  // (a) No forgetting: one step per sample must end at the batch optimum of the whole record.
  {
    LiveFirOptions o;
    o.order = n;
    o.window_samples = std::numeric_limits<double>::infinity();
    o.baseline_samples = K;
    LiveFir live = make(o);
    for (int t = 0; t < N; ++t) live.feed(s.u(t), s.y(t));
    const LiveEstimate est = live.snapshot();
    ASSERT_TRUE(est.available) << est.message;
    std::printf(
        "[ measured ] no forgetting: live gain %.4f, batch %.4f (rel %.2e); -2 log p live %.4f, batch %.4f; lambda "
        "%.5f vs %.5f; steps %ld, accepted %ld, evaluations %ld\n",
        est.gain, batch.gain, std::abs(est.gain / batch.gain - 1.0), est.neg2_log_marglik, batch.neg2_log_marglik,
        est.hyper.kernel.lambda, batch.hyper.kernel.lambda, live.counters().steps, live.counters().steps_accepted,
        live.counters().evaluations);
    EXPECT_NEAR(est.gain, batch.gain, 1e-3 * std::abs(batch.gain));
    EXPECT_LT(est.neg2_log_marglik - batch.neg2_log_marglik, 0.5);
    EXPECT_NEAR(batch.gain, true_gain, 0.05 * true_gain);
  }
  // (b) W = 1200: the live estimate against the batch tune of its own forgotten factor.
  {
    LiveFirOptions o;
    o.order = n;
    o.window_samples = 1200.0;
    o.baseline_samples = K;
    LiveFir live = make(o);
    double worst_late = 0.0;
    for (int t = 0; t < N; ++t) {
      live.feed(s.u(t), s.y(t));
      if (t >= 2400) worst_late = std::max(worst_late, std::abs(live.snapshot().gain / true_gain - 1.0));
    }
    const QrData d = live.qr_data();
    const TuneResult tr = tune(d, KernelKind::ss, Hyper{{1.0, 0.987, 0.0}, least_squares_noise_variance(d)}, {});
    const Evaluation ref = evaluate(d, KernelKind::ss, tr.hyper.kernel, tr.hyper.sigma2);
    const double ref_gain = ref.theta.sum();
    const LiveEstimate est = live.snapshot();
    std::printf(
        "[ measured ] W = 1200: live gain %.4f, batch on the forgotten factor %.4f (rel %.2e); -2 log p gap %.4f; "
        "worst |gain/true - 1| over the last 1200 samples %.3f\n",
        est.gain, ref_gain, std::abs(est.gain / ref_gain - 1.0), est.neg2_log_marglik - tr.criterion, worst_late);
    EXPECT_NEAR(est.gain, ref_gain, 1e-3 * std::abs(ref_gain));
    EXPECT_LT(est.neg2_log_marglik - tr.criterion, 1.0);
    EXPECT_LT(worst_late, 0.10);
  }
}

TEST(LiveFir, TracksAGainStepWithinOneAndAHalfWindows) {
  // Seed 41: tau 20 s, gain 10 for t < 3000 s and 15 from then on, phase-like input,
  // SNR 10 (computed over the whole record), N = 6000, W = 600, n = 100, K = 60, ML tuning.
  const int n = 100, K = 60, N = 6000, change = 3000;
  const double W = 600.0;
  Rng rng(41);
  const Eigen::VectorXd u0 = phase_input(N, K, rng);
  std::vector<double> gain(N, 10.0);
  std::fill(gain.begin() + change, gain.end(), 15.0);
  const Simulated s = first_order(u0, gain, 20.0, 300.0, 10.0, rng);

  LiveFirOptions o;
  o.order = n;
  o.window_samples = W;
  o.baseline_samples = K;
  LiveFir live = make(o);
  int first_tracking = -1, reached = -1;
  double max_before = -1e300, min_before = 1e300, max_dev_late = 0.0, last_before = 0.0;
  const int late = change + static_cast<int>(1.5 * W);
  for (int t = 0; t < N; ++t) {
    live.feed(s.u(t), s.y(t));
    if (live.state() != LiveState::tracking) continue;
    if (first_tracking < 0) first_tracking = t;
    const double g = live.snapshot().gain;
    if (t < change) {
      max_before = std::max(max_before, g);
      if (t >= 1000) min_before = std::min(min_before, g);
      last_before = g;
    } else if (reached < 0 && std::abs(g / 15.0 - 1.0) <= 0.10) {
      reached = t;
    }
    if (t >= late) max_dev_late = std::max(max_dev_late, std::abs(g / 15.0 - 1.0));
  }
  std::printf(
      "[ measured ] tracking from t = %d; gain before the change in [%.3f, %.3f] (t >= 1000), %.3f at the change; "
      "within 10 %% of 15 after %d samples (%.2f W); worst |gain/15 - 1| from 1.5 W after the change on %.3f; steps "
      "%ld, accepted %ld\n",
      first_tracking, min_before, max_before, last_before, reached - change, (reached - change) / W, max_dev_late,
      live.counters().steps, live.counters().steps_accepted);
  EXPECT_EQ(first_tracking, 2 * n - 1);      // the warm-up: 2n samples used
  EXPECT_LT(max_before, 13.5);               // never near 15 before the change
  EXPECT_NEAR(last_before, 10.0, 1.0);
  ASSERT_GE(reached, 0) << "never reached 15 +- 10 %";
  EXPECT_LE(reached - change, static_cast<int>(1.5 * W));
  EXPECT_LT(max_dev_late, 0.10);             // and stays there
}

TEST(LiveFir, AcceptedStepsDescendTheCostOnTheSameData) {
  // Seed 51: n = 30, W = 200, K = 20, DC kernel (three hyperparameters), joint sigma^2.
  // A step is judged by the trapezoid rule on gradients one sample apart, so it is not an
  // exact descent test; measured on the data now in the factor, the cost at the accepted
  // hyperparameters is compared with the cost at the previous ones. A refused step keeps them.
  const int n = 30, K = 20, N = 700;
  Rng rng(51);
  const Eigen::VectorXd u0 = phase_input(N, K, rng);
  std::vector<double> gain(N, 10.0);
  std::fill(gain.begin() + 400, gain.end(), 6.0);
  const Simulated s = first_order(u0, gain, 8.0, 40.0, 5.0, rng);
  LiveFirOptions o;
  o.kernel = KernelKind::dc;
  o.order = n;
  o.window_samples = 200.0;
  o.baseline_samples = K;
  o.tune.noise = NoiseMode::joint;
  LiveFir live = make(o);
  long checked = 0, accepted = 0, uphill = 0;
  double worst = 0.0, total = 0.0;
  for (int t = 0; t < N; ++t) {
    const bool was_tracking = live.state() == LiveState::tracking;
    const Hyper before = live.hyper();
    live.feed(s.u(t), s.y(t));
    if (!was_tracking) continue;
    ++checked;
    const LiveEstimate est = live.snapshot();
    ASSERT_TRUE(est.available);
    if (!live.last_step_accepted()) {
      EXPECT_EQ(live.hyper().kernel.lambda, before.kernel.lambda);
      EXPECT_EQ(live.hyper().sigma2, before.sigma2);
      continue;
    }
    ++accepted;
    const QrData d = live.qr_data();
    const double old_cost =
        ml_cost_gradient(d, KernelKind::dc, NoiseMode::joint, to_z(KernelKind::dc, NoiseMode::joint, before), 0.0).cost;
    const double change = est.neg2_log_marglik - old_cost;
    total += change;
    if (change > 0) ++uphill;
    worst = std::max(worst, change);
  }
  std::printf("[ measured ] %ld steps, %ld accepted, %ld of them uphill (worst %+.2e), summed change %+.3f\n", checked,
              accepted, uphill, worst, total);
  EXPECT_GT(checked, 400);
  EXPECT_EQ(live.counters().steps, checked);
  EXPECT_GT(accepted, checked / 2);
  EXPECT_LT(uphill, accepted / 10);  // the rule errs rarely,
  EXPECT_LT(worst, 0.05);            // and then by little (-2 log p units),
  EXPECT_LT(total, 0.0);             // and the accepted steps descend overall
}

// Constant-offset mode (live.h, Offsets): the factor of [1 Phi Y] under forgetting, whose
// trailing block is the forgotten problem with the weighted mean projected out, and with
// no forgetting the live estimate is fit_fir's with offset = constant (fir.h), to rounding.
TEST(LiveFir, ConstantOffsetIsTheBatchConstantFit) {
  // Seed 71: the first-order system (gain 10, tau 20 s) on a phase-like input after 60 s
  // of rest, output offset 300, SNR 10, N = 800, n = 50; SS kernel.
  const int n = 50, N = 800;
  Rng rng(71);
  const Eigen::VectorXd u0 = phase_input(N, 60, rng);
  const Simulated s = first_order(u0, std::vector<double>(N, 10.0), 20.0, 300.0, 10.0, rng);

  // (a) W = 100 (f = 0.99): the live factor against the weighted batch with the weighted
  // mean projected out, mid-stream and at the end, both prewindows.
  for (Prewindow pre : {Prewindow::hold, Prewindow::zero}) {
    LiveFirOptions o;
    o.order = n;
    o.window_samples = 100.0;
    o.offset = OffsetMode::constant;
    o.prewindow = pre;
    o.tune.tuning = Tuning::fixed;
    LiveFir live = make(o);
    EXPECT_EQ(live.state(), LiveState::warming_up);  // no baseline in this mode
    for (int t = 0; t < N; ++t) {
      EXPECT_EQ(live.feed(s.u(t), s.y(t)), FeedStatus::used);
      const int T = t + 1;
      if (T != 237 && T != N) continue;
      const QrData a = live.qr_data();
      const QrData b = forgotten_batch_constant(s.u, s.y, n, live.forgetting(), pre, T);
      const FactorDiff diff = factor_diff(a, b);
      EXPECT_LT(diff.gram, 1e-9) << "T = " << T;
      EXPECT_LT(diff.cross, 1e-9) << "T = " << T;
      EXPECT_LT(diff.resid, 1e-9) << "T = " << T;
      EXPECT_NEAR(a.n_samples, b.n_samples, 1e-12 * b.n_samples);
    }
    EXPECT_EQ(live.baseline_input(), 0.0);
    EXPECT_EQ(live.baseline_output(), 0.0);
  }

  // (b) No forgetting, fixed hyperparameters (lambda 0.95, c = 1, sigma^2 = 4) and ML
  // tuning: the live estimate is fit_fir's (offset = constant) on the same record.
  FirOptions bo;
  bo.order = n;
  bo.offset = OffsetMode::constant;
  for (Tuning tuning : {Tuning::fixed, Tuning::ml}) {
    bo.tune.tuning = tuning;
    LiveFirOptions o;
    o.order = n;
    o.window_samples = std::numeric_limits<double>::infinity();
    o.offset = OffsetMode::constant;
    o.tune.tuning = tuning;
    if (tuning == Tuning::fixed) {
      bo.kernel_params = o.kernel_params = {1.0, 0.95, 0.0};
      bo.sigma2 = o.sigma2 = 4.0;
    } else {
      bo.kernel_params = o.kernel_params = {1.0, 0.987, 0.0};
      bo.sigma2.reset();
      o.sigma2.reset();
    }
    const FirModel batch = fit_fir(s.u, s.y, bo);
    ASSERT_NE(batch.status, FitStatus::failed) << batch.message;
    LiveFir live = make(o);
    for (int t = 0; t < N; ++t) live.feed(s.u(t), s.y(t));
    ASSERT_EQ(live.state(), LiveState::tracking);
    const FirModel m = live.fir_model(true);
    ASSERT_NE(m.status, FitStatus::failed) << m.message;
    const double r = rel(m.impulse_response, batch.impulse_response);
    std::printf(
        "[ measured ] constant offset, no forgetting, %s: |theta_live - theta_batch| / |theta_batch| = %.2e, gain "
        "%.8f vs %.8f, constant %.6f vs %.6f, -2 log p %.6f vs %.6f\n",
        std::string(to_string(tuning)).c_str(), r, m.gain, batch.gain, m.baseline_output, batch.baseline_output,
        m.neg2_log_marglik, batch.neg2_log_marglik);
    EXPECT_EQ(m.offset, OffsetMode::constant);
    EXPECT_EQ(m.baseline_samples, 0);
    EXPECT_EQ(m.baseline_input, 0.0);
    // Fixed: the same estimator on the same data. ML: the per-sample steps end at the
    // batch optimum to the optimiser's tolerance (GainConvergesToTheBatchEstimate...).
    const double tol = tuning == Tuning::fixed ? 1e-8 : 1e-3;
    EXPECT_LT(r, tol);
    EXPECT_NEAR(m.gain, batch.gain, tol * std::abs(batch.gain));
    EXPECT_NEAR(m.baseline_output, batch.baseline_output, tol * std::abs(batch.baseline_output));
    EXPECT_NEAR(m.fit, batch.fit, tuning == Tuning::fixed ? 1e-9 : 1e-4);
    EXPECT_EQ(m.n_samples, N);
    if (tuning == Tuning::fixed) {
      EXPECT_NEAR(m.neg2_log_marglik, batch.neg2_log_marglik, 1e-8 * std::abs(batch.neg2_log_marglik));
      EXPECT_LT(rel(m.impulse_response_sd, batch.impulse_response_sd), 1e-7);
      EXPECT_NEAR(m.dof, batch.dof, 1e-7 * batch.dof);
      EXPECT_EQ(m.time_index_s, batch.time_index_s);
    } else {
      EXPECT_LT(m.neg2_log_marglik - batch.neg2_log_marglik, 0.5);
    }
    // The same predictions (the constant is the model's output level on the raw input).
    EXPECT_LT(rel(predict(m, s.u), predict(batch, s.u)), tol);
  }
}

// A response nonlinear in the input code, as the virtual athlete's MET levels (rest 1.3,
// descent 3.5, ascent 8.8 for codes 0, 1, 2): after the rest, the record alternates codes
// 1 and 2. With the constant estimated on the forgotten data the live model's gain ends
// at the 1 -> 2 step; anchored at the rest baseline it stays a compromise with the 0 -> 1
// slope. The rest is forgotten only slowly in effect: its rows do not fit the line through
// codes 1 and 2 (misfit ~ the 0 -> 1 level error, here 700, against a noise sd ~ 40), and
// the 1 <-> 2 alternation determines the constant and sum(theta) apart only through its
// transients, so rows of weight f^T still pull the gain while f^T (misfit / sd)^2 is not
// small: measured below at a few multiples of W after the rest.
TEST(LiveFir, ConstantOffsetRecoversTheRecentStepOfANonlinearResponse) {
  // Seed 81: levels 300, 800 and 2000 (output units) for codes 0, 1, 2 (steps of 500 and
  // 1200 per unit), a first-order response (tau 12 s) to the level, output noise at SNR
  // 20 (variance ratio); 150 s of rest, then codes 1 and 2 alternating, each held 30 to
  // 90 s, N = 3600; n = 60, W = 300, SS kernel, ML tuning, one step per sample, the batch
  // tune after 400 samples (250 into the exercise, as the daemon's warm-up: a tune on the
  // rest alone, a constant input, would start the steps from a degenerate optimum).
  const int n = 60, N = 3600, rest = 150;
  const double W = 300.0, step_gain = 1200.0, tau = 12.0;
  Rng rng(81);
  const NonlinearRecord rec = nonlinear_record(N, rest, 0, tau, rng);
  const Eigen::VectorXd& code = rec.code;
  const Simulated& s = rec.sim;
  const double* level_of = kNonlinearLevels;
  // The true FIR of one code unit on the 1 -> 2 step, truncated to n lags.
  const double truth = step_gain * (1.0 - std::exp(-n / tau));

  LiveFirOptions o;
  o.order = n;
  o.window_samples = W;
  o.offset = OffsetMode::constant;
  o.warmup_samples = 400;
  LiveFir live = make(o);
  LiveFirOptions ob = o;
  ob.offset = OffsetMode::baseline;
  ob.baseline_samples = rest;
  LiveFir anchored = make(ob);
  LiveFirOptions os = o;
  os.window = LiveWindow::sliding;
  LiveFir slid = make(os);
  // The sliding window holds no row whose regressor reaches into the rest from W + n
  // samples after it: from then on its model is that of codes 1 and 2 alone.
  const int clear = rest + static_cast<int>(W) + n;
  double slid_worst = 0.0;
  std::printf("[ measured ] nonlinear levels, live gain with the constant (anchored at the rest baseline) [sliding]:");
  for (int t = 0; t < N; ++t) {
    live.feed(code(t), s.y(t));
    anchored.feed(code(t), s.y(t));
    slid.feed(code(t), s.y(t));
    if (t + 1 >= clear && (t + 1 - clear) % 30 == 0)
      slid_worst = std::max(slid_worst, std::abs(slid.snapshot().gain - truth) / truth);
    if (t + 1 > rest && (t + 1 - rest) % static_cast<int>(2 * W) == 0)
      std::printf(" %.0f W: %.1f (%.1f) [%.1f];", (t + 1 - rest) / W, live.snapshot().gain, anchored.snapshot().gain,
                  slid.snapshot().gain);
  }
  std::printf(" truth %.1f; sliding, every 30 s from W + n after the rest: worst %.1f %%\n", truth,
              100.0 * slid_worst);
  const LiveEstimate est = live.snapshot(), base = anchored.snapshot();
  ASSERT_TRUE(est.available && base.available);
  // The live estimate against the batch ML tune of its own forgotten factor.
  const QrData d = live.qr_data();
  const TuneResult tr = tune(d, KernelKind::ss, Hyper{{1.0, 0.987, 0.0}, least_squares_noise_variance(d)}, {});
  const double ref_gain = evaluate(d, KernelKind::ss, tr.hyper.kernel, tr.hyper.sigma2).theta.sum();
  // The level the constant stands for: code 0's output on the line through the levels of
  // codes 1 and 2, 2000 - 2 x 1200 = -400.
  std::printf(
      "[ measured ] at the end: gain %.1f (batch tune of its factor %.1f), anchored %.1f; constant %.1f (line: %.1f)\n",
      est.gain, ref_gain, base.gain, est.intercept, level_of[2] - 2.0 * step_gain);
  EXPECT_NEAR(est.gain, truth, 0.05 * truth);
  EXPECT_NEAR(est.gain, ref_gain, 2e-3 * std::abs(ref_gain));
  EXPECT_NEAR(est.intercept, level_of[2] - 2.0 * step_gain, 0.1 * step_gain);
  EXPECT_LT(base.gain, 0.9 * truth);  // the anchored model's compromise
  EXPECT_LT(slid_worst, 0.10);  // the sliding window has forgotten the rest for good
}

// The input map (live.h, Input map): the problem of the map's offset delta is, to
// rounding, the batch factor of the forgotten data with the input mapped by fir_input()
// (fir.h), and delta is where the profile marginal likelihood is lowest. Seed 91: phase
// codes after 60 s of rest (K = 30), a random decaying FIR of the codes plus noise;
// n = 20, W = 80, fixed hyperparameters, so that the factor alone is compared.
TEST(LiveFir, InputMapProblemIsTheBatchFactorOfTheMappedInput) {
  const int n = 20, K = 30, N = 500;
  Rng rng(91);
  const Eigen::VectorXd u = phase_input(N, 60, rng);
  Eigen::VectorXd g(n);
  for (int k = 0; k < n; ++k) g(k) = 40.0 * std::pow(0.85, k) * (1.0 + 0.2 * rng.normal());
  // The truth is off the line: rest at 0.6 on the axis of codes 1 and 2.
  Eigen::VectorXd mapped = u;
  for (double& v : mapped) v = fir_input(v, 0.6);
  Eigen::VectorXd y = (fir_regressor(mapped, n, Prewindow::hold) * g).array() + 300.0;
  for (int t = 0; t < N; ++t) y(t) += 5.0 * rng.normal();

  LiveFirOptions o;
  o.order = n;
  o.window_samples = 80.0;
  o.baseline_samples = K;
  o.input_map = InputMap::baseline_offset;
  o.input_offset_period = 25;
  o.tune.tuning = Tuning::fixed;
  o.kernel_params = {400.0, 0.85, 0.0};
  LiveFir live = make(o);
  double worst = 0.0;
  long searches = 0;
  int profiles = 0;
  const auto problem_of = [&](double delta, int T) {
    Eigen::VectorXd v = u;
    for (double& x : v) x = fir_input(x, delta);
    return forgotten_batch(v, y, n, live.forgetting(), K, Prewindow::hold, T);
  };
  const auto cost = [&](double delta, int T) {
    const QrData q = problem_of(delta, T);
    return evaluate(q, KernelKind::ss, o.kernel_params, least_squares_noise_variance(q)).neg2_log_marglik;
  };
  for (int t = 0; t < N; ++t) {
    live.feed(u(t), y(t));
    const int T = t + 1;
    // From 100 samples: 40 after the rest, so that the factor holds exercise rows.
    if (live.state() != LiveState::tracking || T < 100) continue;
    const double delta = live.input_offset();
    const bool searched = live.counters().offset_searches > searches;
    searches = live.counters().offset_searches;
    if (T % 50 == 0 || T == N) {
      const FactorDiff diff = factor_diff(live.qr_data(), problem_of(delta, T));
      worst = std::max({worst, diff.gram, diff.cross, diff.resid});
      EXPECT_NEAR(live.qr_data().n_samples, problem_of(delta, T).n_samples, 1e-12 * live.qr_data().n_samples);
    }
    // Just after a search, delta is the profile's minimum (to the search's 1e-3): both
    // neighbours 0.01 away cost more. Unless it is on a bound of the range: 40 s into the
    // exercise the profile still falls beyond -1 (only one exercise level seen).
    if (searched && delta > o.input_offset_min + 0.01 && delta < o.input_offset_max - 0.01) {
      ++profiles;
      const double c0 = cost(delta, T);
      EXPECT_LE(c0, cost(delta + 0.01, T)) << "T = " << T << ", delta " << delta;
      EXPECT_LE(c0, cost(delta - 0.01, T)) << "T = " << T << ", delta " << delta;
    }
  }
  std::printf("[ measured ] input map: worst factor difference %.2e, delta %.4f (truth 0.6), %ld searches\n", worst,
              live.input_offset(), live.counters().offset_searches);
  EXPECT_LT(worst, 1e-9);
  EXPECT_GT(profiles, 10);
  EXPECT_NEAR(live.input_offset(), 0.6, 0.05);
  EXPECT_EQ(live.fir_model().input_offset, live.input_offset());
}

// Seed 81 as ConstantOffsetRecoversTheRecentStepOfANonlinearResponse (levels 300, 800,
// 2000 for codes 0, 1, 2; rest 0.583 on the line of codes 1 and 2), 150 s of rest, the
// alternation, and 150 s of rest again at the end; no forgetting, ML tuning: the map's
// gain is the 1 -> 2 step and its offset the rest's place, where the linear model
// anchored at the rest keeps the compromise; its prediction on the data is the better one.
TEST(LiveFir, InputMapRecoversTheStepOfALevelOffTheLine) {
  const int n = 60, N = 1500, rest = 150;
  const double step_gain = 1200.0, tau = 12.0;
  Rng rng(81);
  const NonlinearRecord rec = nonlinear_record(N, rest, rest, tau, rng);
  const Eigen::VectorXd& code = rec.code;
  const Simulated& s = rec.sim;
  const double* level_of = kNonlinearLevels;
  const double truth = step_gain * (1.0 - std::exp(-n / tau));
  const double rest_on_the_line = (level_of[0] - (level_of[2] - 2.0 * step_gain)) / step_gain;

  LiveFirOptions o;
  o.order = n;
  o.window_samples = HUGE_VAL;
  o.baseline_samples = rest;
  o.warmup_samples = 400;
  o.input_map = InputMap::baseline_offset;
  LiveFir mapped = make(o);
  LiveFirOptions ol = o;
  ol.input_map = InputMap::linear;
  LiveFir linear = make(ol);
  for (int t = 0; t < N; ++t) {
    mapped.feed(code(t), s.y(t));
    linear.feed(code(t), s.y(t));
  }
  const FirModel m = mapped.fir_model(), l = linear.fir_model();
  ASSERT_NE(m.status, FitStatus::failed) << m.message;
  ASSERT_NE(l.status, FitStatus::failed) << l.message;
  const double fit_m = fit_ratio(predict(m, code), s.y), fit_l = fit_ratio(predict(l, code), s.y);
  std::printf("[ measured ] input map: gain %.1f (truth %.1f; linear %.1f), offset %.3f (truth %.3f), fit %.3f "
              "(linear %.3f)\n",
              m.gain, truth, l.gain, m.input_offset, rest_on_the_line, fit_m, fit_l);
  EXPECT_NEAR(m.gain, truth, 0.05 * truth);
  EXPECT_NEAR(m.input_offset, rest_on_the_line, 0.05);
  EXPECT_LT(l.gain, 0.9 * truth);
  EXPECT_GT(fit_m, fit_l);
}

TEST(LiveFir, StatesCountersAndSnapshots) {
  // Seed 61: n = 10, K = 5, warm-up 2n = 20 samples used.
  const int n = 10, K = 5;
  Rng rng(61);
  LiveFirOptions o;
  o.order = n;
  o.window_samples = 100.0;
  o.baseline_samples = K;
  LiveFir live = make(o);
  EXPECT_EQ(live.state(), LiveState::collecting_baseline);
  EXPECT_FALSE(live.snapshot().available);
  EXPECT_EQ(live.fir_model().status, FitStatus::failed);
  double u = 0.0;
  for (int t = 0; t < 200; ++t) {
    if (t >= K && t % 15 == 0) u = rng.integer(0, 2);
    const double y = 100.0 + 3.0 * u + rng.normal();
    live.feed(u, y);
    const int fed = t + 1;
    const LiveState expected = fed < K       ? LiveState::collecting_baseline
                               : fed < 2 * n ? LiveState::warming_up
                                             : LiveState::tracking;
    EXPECT_EQ(live.state(), expected) << fed;
    EXPECT_EQ(live.counters().samples_used, fed < K ? 0 : fed);
  }
  const LiveCounters& c = live.counters();
  EXPECT_EQ(c.samples_fed, 200);
  EXPECT_EQ(c.steps, 200 - 2 * n);
  EXPECT_GT(c.steps_accepted, 0);
  // The batch tune (at least 5 starts), the Hessian (p + 1 = 3), then exactly one per step.
  EXPECT_GE(c.evaluations, c.steps + 8);
  EXPECT_LT(c.evaluations, c.steps + 8 + 200);
  EXPECT_NEAR(live.baseline_output(), 100.0, 1.0);
  EXPECT_EQ(live.baseline_input(), 0.0);
  // The cached estimate equals a fresh evaluation at the same hyperparameters.
  const LiveEstimate fast = live.snapshot(false), full = live.snapshot(true);
  ASSERT_TRUE(fast.available && full.available);
  EXPECT_LT(rel(fast.theta, full.theta), 1e-12);
  EXPECT_EQ(fast.theta_sd.size(), 0);
  ASSERT_EQ(full.theta_sd.size(), n);
  EXPECT_TRUE((full.theta_sd.array() > 0).all());
  EXPECT_GT(full.dof, 0.0);
  EXPECT_LT(full.dof, n);
  EXPECT_NEAR(fast.step_response(n - 1), fast.gain, 1e-12);
  const FirModel m = live.fir_model(true);
  EXPECT_NE(m.status, FitStatus::failed) << m.message;
  EXPECT_EQ(m.order, n);
  EXPECT_EQ(m.kernel, KernelKind::ss);
  EXPECT_EQ(m.tuning, Tuning::ml);
  EXPECT_EQ(m.offset, OffsetMode::baseline);
  EXPECT_EQ(m.baseline_samples, K);
  EXPECT_EQ(m.impulse_response_sd.size(), n);
  EXPECT_NEAR(m.gain, 3.0, 0.5);
  EXPECT_GT(m.fit, 0.3);  // noise sd 1 against steps of 3 per level
  EXPECT_EQ(m.n_samples, static_cast<int>(std::lround(100.0 * (1.0 - std::pow(0.99, 200)))));
}

TEST(LiveFir, RefusesBadOptionsWithAClearMessage) {
  auto refused = [](LiveFirOptions o) {
    LiveFirCreated c = LiveFir::create(o);
    EXPECT_FALSE(c.estimator.has_value());
    EXPECT_EQ(c.message, validate(o));
    return c.message;
  };
  LiveFirOptions o;
  o.order = 100;
  o.window_samples = 199.0;
  EXPECT_NE(refused(o).find("below 2n = 200"), std::string::npos) << refused(o);
  o.window_samples = std::nan("");
  EXPECT_NE(refused(o).find("below 2n"), std::string::npos);
  o.window_samples = 200.0;  // exactly 2n is allowed
  EXPECT_TRUE(LiveFir::create(o).estimator.has_value());
  o.window_samples = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(LiveFir::create(o).estimator.has_value());

  LiveFirOptions bad_n;
  bad_n.order = 0;
  EXPECT_NE(refused(bad_n).find("order must be at least 1"), std::string::npos);
  bad_n.order = -3;
  EXPECT_NE(refused(bad_n).find("order must be at least 1"), std::string::npos);

  LiveFirOptions bad_k;
  bad_k.baseline_samples = 0;
  EXPECT_NE(refused(bad_k).find("baseline_samples must be at least 1"), std::string::npos);
  bad_k.offset = OffsetMode::constant;  // no baseline in this mode: K is not used
  ASSERT_TRUE(validate(bad_k).empty());
  LiveFir no_baseline = make(bad_k);
  EXPECT_EQ(no_baseline.feed(std::nan(""), 1.0), FeedStatus::refused);  // no input to hold yet
  EXPECT_EQ(no_baseline.feed(1.0, std::nan("")), FeedStatus::output_missing);
  EXPECT_EQ(no_baseline.feed(std::nan(""), 1.0), FeedStatus::input_held);
  EXPECT_EQ(no_baseline.counters().samples_used, 1);

  LiveFirOptions other;
  other.warmup_samples = 100;  // = n
  EXPECT_NE(refused(other).find("warmup_samples"), std::string::npos);
  other = {};
  other.tune.tuning = Tuning::gcv;
  EXPECT_NE(refused(other).find("ml or fixed"), std::string::npos);
  other = {};
  other.sigma2 = -1.0;
  EXPECT_NE(refused(other).find("sigma2"), std::string::npos);
  other = {};
  other.sigma2 = 2.0;
  other.tune.noise = NoiseMode::joint;
  EXPECT_NE(refused(other).find("joint"), std::string::npos);
  EXPECT_TRUE(validate(LiveFirOptions{}).empty());

  // The input map: the rest baseline and the exponential window only (live.h, Input map).
  LiveFirOptions map;
  map.input_map = InputMap::baseline_offset;
  EXPECT_TRUE(validate(map).empty());
  map.offset = OffsetMode::constant;
  EXPECT_NE(refused(map).find("needs offset baseline"), std::string::npos) << refused(map);
  map.offset = OffsetMode::baseline;
  map.window = LiveWindow::sliding;
  EXPECT_NE(refused(map).find("exponential window"), std::string::npos);
  map.window = LiveWindow::exponential;
  map.input_offset_min = 1.0;
  map.input_offset_max = 0.5;
  EXPECT_NE(refused(map).find("input_offset_min must be below input_offset_max"), std::string::npos);
  map.input_offset_min = -1.0;
  map.input_offset_period = 0;
  EXPECT_NE(refused(map).find("input_offset_period"), std::string::npos);
  map.input_offset_period = 10;
  map.input_offset_step = 0.0;
  EXPECT_NE(refused(map).find("input_offset_step"), std::string::npos);
}

}  // namespace
}  // namespace physiod::identification
