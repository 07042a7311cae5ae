// Kernel-regularised FIR identification checked against references: the O(N^3) brute-force
// marginal likelihood, finite-difference gradients, eigenvalues of the kernels, and a known
// FIR system recovered from noisy data (seeds documented in each test).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "model/identification/fir.h"

namespace physiod::identification {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// -2 log p(Y) = Y^T Z^-1 Y + log det Z and theta = P Phi^T Z^-1 Y, straight from the definition.
struct BruteForce {
  double neg2_log_marglik;
  VectorXd theta;
};
BruteForce brute_force(const MatrixXd& Phi, const VectorXd& Y, const MatrixXd& P, double sigma2) {
  const Eigen::Index N = Phi.rows();
  const MatrixXd Z = Phi * P * Phi.transpose() + sigma2 * MatrixXd::Identity(N, N);
  const Eigen::LDLT<MatrixXd> ldlt(Z);
  const VectorXd a = ldlt.solve(Y);
  return {Y.dot(a) + ldlt.vectorD().array().log().sum(), P * Phi.transpose() * a};
}

double rel(double a, double b) { return std::abs(a - b) / std::max(std::abs(b), 1e-300); }

TEST(FirMarginalLikelihood, QrFormEqualsBruteForceOnRandomProblems) {
  std::mt19937 rng(20261213);
  std::normal_distribution<double> gauss;
  std::uniform_real_distribution<double> unif(0.0, 1.0);
  int checked = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const int n = 5 + static_cast<int>(unif(rng) * 30);
    const int N = n + 10 + static_cast<int>(unif(rng) * 100);
    VectorXd u(N), Y(N);
    for (int t = 0; t < N; ++t) u(t) = gauss(rng);
    const MatrixXd Phi = fir_regressor(u, n, trial % 2 ? Prewindow::hold : Prewindow::zero);
    for (int t = 0; t < N; ++t) Y(t) = 3.0 * gauss(rng) + (t > 0 ? 2.0 * u(t - 1) : 0.0);
    const auto kind = static_cast<KernelKind>(trial % 4);
    KernelParams k{0.1 + 5.0 * unif(rng), 0.5 + 0.49 * unif(rng), -0.9 + 1.8 * unif(rng)};
    const double sigma2 = 0.1 + 4.0 * unif(rng);
    const MatrixXd P = kernel_matrix(kind, k, n);
    const QrData d = compress(Phi, Y, N);
    const Evaluation e = evaluate(d, kind, k, sigma2);
    const BruteForce b = brute_force(Phi, Y, P, sigma2);
    EXPECT_LT(rel(e.neg2_log_marglik, b.neg2_log_marglik), 1e-8) << "trial " << trial << " kernel " << to_string(kind);
    EXPECT_LT((e.theta - b.theta).norm() / b.theta.norm(), 1e-8) << "trial " << trial;
    EXPECT_NEAR(e.rss, (Y - Phi * b.theta).squaredNorm(), 1e-8 * Y.squaredNorm());
    ++checked;
  }
  EXPECT_EQ(checked, 40);
}

TEST(FirMarginalLikelihood, DofAndPosteriorSdMatchTheirDefinitions) {
  std::mt19937 rng(7);
  std::normal_distribution<double> gauss;
  const int n = 12, N = 80;
  VectorXd u(N), Y(N);
  for (int t = 0; t < N; ++t) u(t) = gauss(rng), Y(t) = gauss(rng);
  const MatrixXd Phi = fir_regressor(u, n, Prewindow::zero);
  const MatrixXd P = kernel_matrix(KernelKind::tc, {2.0, 0.8, 0}, n);
  const double s2 = 0.7;
  const Evaluation e = evaluate(compress(Phi, Y, N), KernelKind::tc, {2.0, 0.8, 0}, s2, {.dof = true, .posterior_sd = true});
  const MatrixXd Z = Phi * P * Phi.transpose() + s2 * MatrixXd::Identity(N, N);
  const MatrixXd hat = Phi * P * Phi.transpose() * Z.inverse();
  EXPECT_NEAR(e.dof, hat.trace(), 1e-9);
  const MatrixXd cov = P - P * Phi.transpose() * Z.inverse() * Phi * P;
  for (int i = 0; i < n; ++i) EXPECT_NEAR(e.theta_sd(i), std::sqrt(cov(i, i)), 1e-9);
}

TEST(FirKernels, AllArePositiveSemidefiniteAtOrder400UpToLambda0999) {
  const int n = 400;
  for (double lambda : {0.5, 0.9, 0.98, 0.99, 0.995, 0.999}) {
    for (KernelKind kind : {KernelKind::tc, KernelKind::ss, KernelKind::dc, KernelKind::di}) {
      for (double rho : has_rho(kind) ? std::vector<double>{-0.9, 0.3, 0.99} : std::vector<double>{0.0}) {
        const MatrixXd P = kernel_matrix(kind, {1.0, lambda, rho}, n);
        ASSERT_TRUE(P.isApprox(P.transpose()));
        const VectorXd ev = Eigen::SelfAdjointEigenSolver<MatrixXd>(P, Eigen::EigenvaluesOnly).eigenvalues();
        // Rounding leaves eigenvalues of order eps * |P|; a kernel that is not PSD goes far below.
        EXPECT_GE(ev.minCoeff(), -1e-13 * ev.maxCoeff()) << to_string(kind) << " lambda " << lambda << " rho " << rho;
      }
    }
  }
}

TEST(FirKernels, RunningSumProductEqualsTheDenseProductAtOrder400) {
  // times_kernel(A) against A * kernel_matrix() for an upper-triangular A (as R1 is) and a
  // dense one, n = 400, every kernel, lambda up to 0.999, rho of both signs. Seed 11.
  std::mt19937 rng(11);
  std::normal_distribution<double> gauss;
  const int n = 400;
  MatrixXd dense(n, n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) dense(i, j) = gauss(rng);
  const MatrixXd upper = dense.triangularView<Eigen::Upper>();
  double worst = 0.0;
  for (double lambda : {0.5, 0.9, 0.98, 0.999}) {
    for (KernelKind kind : {KernelKind::tc, KernelKind::ss, KernelKind::dc, KernelKind::di}) {
      for (double rho : has_rho(kind) ? std::vector<double>{-0.9, 0.3, 0.99} : std::vector<double>{0.0}) {
        const KernelParams k{2.5, lambda, rho};
        const MatrixXd P = kernel_matrix(kind, k, n);
        for (const MatrixXd* A : {&upper, static_cast<const MatrixXd*>(&dense)}) {
          const MatrixXd ref = *A * P;
          const double err = (times_kernel(*A, kind, k) - ref).norm() / ref.norm();
          worst = std::max(worst, err);
          EXPECT_LT(err, 1e-12) << to_string(kind) << " lambda " << lambda << " rho " << rho;
        }
      }
    }
  }
  std::printf("[ measured ] worst relative difference %.2e\n", worst);
}

TEST(FirMarginalLikelihood, BlockedProductsEqualDenseOnesAtOrder400) {
  // data_covariance() and whitened_gram_upper() work by 64-row blocks; at n = 400 against
  // R1 P R1^T + s2 I and R1^T Q^-1 R1 formed densely. Seed 12.
  std::mt19937 rng(12);
  std::normal_distribution<double> gauss;
  const int n = 400, N = 1200;
  VectorXd u(N), Y(N);
  for (int t = 0; t < N; ++t) u(t) = gauss(rng), Y(t) = gauss(rng);
  const QrData d = compress(fir_regressor(u, n, Prewindow::hold), Y, N);
  const MatrixXd P = kernel_matrix(KernelKind::ss, {1.0, 0.98, 0}, n);
  const MatrixXd RP = d.R1 * P;
  MatrixXd Qd = d.R1 * P * d.R1.transpose();
  Qd.diagonal().array() += 0.5;
  const MatrixXd Q = data_covariance(d.R1, RP, 0.5);
  EXPECT_LT((Q - Qd).norm() / Qd.norm(), 1e-13);
  const SpdFactor f(Q);
  ASSERT_EQ(f.status(), FactorStatus::cholesky);
  EXPECT_NEAR(f.log_det(), 2.0 * Qd.llt().matrixLLT().diagonal().array().log().sum(), 1e-9 * n);
  const MatrixXd Wd = d.R1.transpose() * Qd.llt().solve(d.R1);
  const MatrixXd W = f.whitened_gram_upper(d.R1);
  const MatrixXd Wl = W.triangularView<Eigen::Lower>(), Wdl = Wd.triangularView<Eigen::Lower>();
  EXPECT_LT((Wl - Wdl).norm() / Wdl.norm(), 1e-10);
  const VectorXd b = VectorXd::LinSpaced(n, -1.0, 1.0);
  EXPECT_LT((f.solve(b) - Qd.llt().solve(b)).norm() / Qd.llt().solve(b).norm(), 1e-10);
  EXPECT_NEAR(f.inverse_trace(), Qd.inverse().trace(), 1e-9 * Qd.inverse().trace());
}

TEST(FirKernels, TheSeedsPrintedSsFormIsNotPositiveSemidefinite) {
  // Seed eq. 4.8: c/2 e^(-beta min(i,j)) - c/6 e^(-3 beta max(i,j)) -- METHOD.md says it is wrong.
  const int n = 400;
  const double beta = 0.987;
  MatrixXd P(n, n);
  for (int i = 1; i <= n; ++i)
    for (int j = 1; j <= n; ++j)
      P(i - 1, j - 1) = 0.5 * std::exp(-beta * std::min(i, j)) - std::exp(-3 * beta * std::max(i, j)) / 6.0;
  const VectorXd ev = Eigen::SelfAdjointEigenSolver<MatrixXd>(P, Eigen::EigenvaluesOnly).eigenvalues();
  EXPECT_LT(ev.minCoeff(), -1e-6 * ev.maxCoeff());
}

TEST(FirKernels, DerivativesMatchFiniteDifferences) {
  const int n = 30;
  for (KernelKind kind : {KernelKind::tc, KernelKind::ss, KernelKind::dc, KernelKind::di}) {
    const KernelParams k{1.7, 0.93, 0.4};
    const double h = 1e-6;
    KernelParams kp = k, km = k;
    kp.lambda += h, km.lambda -= h;
    const MatrixXd fd = (kernel_matrix(kind, kp, n) - kernel_matrix(kind, km, n)) / (2 * h);
    EXPECT_LT((kernel_dlambda(kind, k, n) - fd).norm(), 1e-6 * fd.norm()) << to_string(kind);
    if (has_rho(kind)) {
      kp = k, km = k;
      kp.rho += h, km.rho -= h;
      const MatrixXd fr = (kernel_matrix(kind, kp, n) - kernel_matrix(kind, km, n)) / (2 * h);
      EXPECT_LT((kernel_drho(k, n) - fr).norm(), 1e-6 * fr.norm());
    }
  }
}

TEST(FirTuning, AnalyticGradientMatchesFiniteDifferences) {
  std::mt19937 rng(99);
  std::normal_distribution<double> gauss;
  const int n = 25, N = 200;
  VectorXd u(N), Y(N);
  for (int t = 0; t < N; ++t) u(t) = gauss(rng);
  for (int t = 0; t < N; ++t) Y(t) = 0.5 * gauss(rng) + (t >= 2 ? 1.5 * u(t - 1) + 0.7 * u(t - 2) : 0.0);
  const QrData d = compress(fir_regressor(u, n, Prewindow::zero), Y, N);
  for (KernelKind kind : {KernelKind::tc, KernelKind::ss, KernelKind::dc, KernelKind::di}) {
    for (NoiseMode noise : {NoiseMode::least_squares, NoiseMode::joint}) {
      const Eigen::VectorXd z = to_z(kind, noise, Hyper{{0.8, 0.7, 0.3}, 0.4});
      const CostGradient cg = ml_cost_gradient(d, kind, noise, z, 0.4);
      for (Eigen::Index i = 0; i < z.size(); ++i) {
        Eigen::VectorXd zp = z, zm = z;
        const double h = 1e-5;
        zp(i) += h, zm(i) -= h;
        const double fd = (ml_cost_gradient(d, kind, noise, zp, 0.4).cost - ml_cost_gradient(d, kind, noise, zm, 0.4).cost) / (2 * h);
        EXPECT_NEAR(cg.grad(i), fd, 1e-5 * std::max(1.0, std::abs(fd))) << to_string(kind) << " z" << i;
      }
    }
  }
}

// A first-order system g(k) = K (1 - a) a^(k-1), a = exp(-1/T), driven by levels 0/1/2 held
// 30 to 90 s (like ascending/descending phases), seed 4242.
struct Simulated {
  VectorXd u, y, y_clean, g_true;
};
Simulated first_order(double K, double T, int N, int n_true, double snr_db, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> level(0, 2), hold(30, 90);
  Simulated s;
  s.u = VectorXd::Zero(N);
  for (int t = 60; t < N;) {
    const int v = level(rng), len = hold(rng);
    for (int k = 0; k < len && t < N; ++k) s.u(t++) = v;
  }
  const double a = std::exp(-1.0 / T);
  s.g_true.resize(n_true);
  for (int k = 0; k < n_true; ++k) s.g_true(k) = K * (1 - a) * std::pow(a, k);
  s.y_clean = fir_regressor(s.u, n_true, Prewindow::zero) * s.g_true;
  const double var = (s.y_clean.array() - s.y_clean.mean()).square().mean();
  std::normal_distribution<double> noise(0.0, std::sqrt(var / std::pow(10.0, snr_db / 10.0)));
  s.y = s.y_clean;
  for (int t = 0; t < N; ++t) s.y(t) += noise(rng);
  return s;
}

TEST(FirFit, RecoversAKnownFirstOrderSystemAt10dB) {
  const Simulated s = first_order(10.0, 20.0, 1200, 400, 10.0, 4242);
  for (KernelKind kind : {KernelKind::tc, KernelKind::ss, KernelKind::dc}) {
    FirOptions o;
    o.kernel = kind;
    o.order = 200;
    o.baseline_samples = 60;
    const FirModel m = fit_fir(s.u, s.y, o);
    ASSERT_NE(m.status, FitStatus::failed) << m.message;
    const double g_err = (m.impulse_response - s.g_true.head(200)).norm() / s.g_true.head(200).norm();
    EXPECT_LT(g_err, 0.15) << to_string(kind);
    EXPECT_NEAR(m.gain, 10.0, 0.5) << to_string(kind);
    // The true step response reaches 75 % at T ln 4 = 27.7 s.
    EXPECT_NEAR(m.time_index_s, 28.0, 4.0) << to_string(kind);
    EXPECT_GT(fit_ratio(predict(m, s.u), s.y_clean), 0.9) << to_string(kind);
    // The posterior band covers most of the truth.
    int covered = 0;
    for (int k = 0; k < 200; ++k) covered += std::abs(m.impulse_response(k) - s.g_true(k)) <= 2.0 * m.impulse_response_sd(k);
    EXPECT_GT(covered, 150) << to_string(kind);
  }
}

TEST(FirFit, EveryTuningMethodGivesAUsableModel) {
  const Simulated s = first_order(8.0, 15.0, 900, 300, 5.0, 77);
  for (Tuning t : {Tuning::ml, Tuning::gcv, Tuning::sure, Tuning::grid, Tuning::fixed}) {
    FirOptions o;
    o.order = 150;
    o.baseline_samples = 60;
    o.tune.tuning = t;
    if (t == Tuning::fixed || t == Tuning::grid) o.sigma2 = 1.0;  // c/sigma^2 ratio for these
    const FirModel m = fit_fir(s.u, s.y, o);
    ASSERT_NE(m.status, FitStatus::failed) << to_string(t) << ": " << m.message;
    EXPECT_GT(fit_ratio(predict(m, s.u), s.y_clean), 0.8) << to_string(t);
  }
}

TEST(FirFit, JointNoiseEstimateIsCloseToTheTrueNoiseVariance) {
  const Simulated s = first_order(10.0, 20.0, 1500, 300, 6.0, 2024);
  FirOptions o;
  o.order = 150;
  o.baseline_samples = 60;
  o.tune.noise = NoiseMode::joint;
  const FirModel m = fit_fir(s.u, s.y, o);
  ASSERT_NE(m.status, FitStatus::failed) << m.message;
  const double true_var = (s.y - s.y_clean).squaredNorm() / 1500.0;
  EXPECT_NEAR(m.noise_variance / true_var, 1.0, 0.15);
}

TEST(FirFit, AutoPicksTheBestMarginalLikelihoodAcrossKernels) {
  const Simulated s = first_order(10.0, 20.0, 900, 300, 5.0, 5);
  FirOptions o;
  o.order = 120;
  o.baseline_samples = 60;
  o.auto_kernel = true;
  const FirModel m = fit_fir(s.u, s.y, o);
  ASSERT_EQ(m.candidates.size(), 4u);
  for (const KernelCandidate& c : m.candidates) EXPECT_LE(m.criterion, c.neg2_log_marglik + 1e-9);
}

TEST(FirFit, ConstantTermAndBaselineGiveTheSameGain) {
  Simulated s = first_order(10.0, 20.0, 1000, 300, 10.0, 31);
  s.y.array() += 350.0;  // a resting VO2
  s.u.array() += 1.0;
  FirOptions o;
  o.order = 150;
  o.baseline_samples = 60;
  const FirModel a = fit_fir(s.u, s.y, o);
  o.offset = OffsetMode::constant;
  const FirModel b = fit_fir(s.u, s.y, o);
  ASSERT_NE(b.status, FitStatus::failed) << b.message;
  EXPECT_NEAR(a.gain, 10.0, 0.6);
  EXPECT_NEAR(b.gain, 10.0, 0.6);
  // Against the noise-free output: at 10 dB the noisy output caps the fit ratio near 0.70.
  EXPECT_GT(fit_ratio(predict(b, s.u), s.y_clean.array() + 350.0), 0.9);
}

TEST(FirFit, BadInputIsAStatusNotACrash) {
  VectorXd u = VectorXd::Constant(300, 2.0), y = VectorXd::LinSpaced(300, 0, 1);
  FirModel m = fit_fir(u, y, {});
  EXPECT_EQ(m.status, FitStatus::failed);
  EXPECT_NE(m.message.find("constant"), std::string::npos);
  u(5) = std::nan("");
  EXPECT_NE(fit_fir(u, y, {}).message.find("NaN"), std::string::npos);
  EXPECT_NE(fit_fir(VectorXd::Zero(20), VectorXd::Zero(20), {}).message.find("too few"), std::string::npos);
  EXPECT_EQ(fit_fir(VectorXd::Zero(200), VectorXd::Zero(100), {}).status, FitStatus::failed);
  const Simulated s = first_order(10.0, 20.0, 300, 100, 10.0, 3);
  m = fit_fir(s.u, s.y, {.order = 400, .baseline_samples = 60});
  EXPECT_EQ(m.order, 250);
  EXPECT_NE(m.message.find("order capped at 250"), std::string::npos);
}

TEST(SpdFactorTest, SingularMatrixFallsBackAndStaysFinite) {
  MatrixXd A = MatrixXd::Zero(4, 4);
  A(0, 0) = 1.0;
  A(1, 1) = -1e-18;  // rounding-negative
  const SpdFactor f(A);
  EXPECT_NE(f.status(), FactorStatus::cholesky);
  EXPECT_TRUE(std::isfinite(f.log_det()));
  EXPECT_TRUE(f.solve(VectorXd::Ones(4)).allFinite());
}

TEST(FitRatioAndTimeIndex, MatchHandComputedValues) {
  VectorXd y(4), yh(4);
  y << 1, 2, 3, 4;
  yh << 1, 2, 3, 5;
  EXPECT_NEAR(fit_ratio(yh, y), 1.0 - 1.0 / std::sqrt(5.0), 1e-12);
  VectorXd step(5);
  step << 0.1, 0.5, 0.8, 1.0, 0.9;
  EXPECT_DOUBLE_EQ(time_index(step, 1.0), 3.0);
  EXPECT_DOUBLE_EQ(time_index(-step, 2.0), 6.0);
}

}  // namespace
}  // namespace physiod::identification
