// One evaluation of the regularised FIR estimate and its marginal likelihood for given
// hyperparameters, from the compressed problem (regression.h). Cost O(n^3), independent of N.
//
// The model: Y = Phi theta + E, theta ~ N(0, P), E ~ N(0, sigma^2 I_N), so
// Y ~ N(0, Z), Z = Phi P Phi^T + sigma^2 I_N and
//   -2 log p(Y) = Y^T Z^-1 Y + log det Z            (the N log 2 pi constant omitted).
// With Phi = Q1 R1 and [Q1 q]^T Y = [r2; r3] (Chen and Ljung 2013), Z is block diagonal
// in the basis of the QR: R1 P R1^T + sigma^2 I_n on the range of Phi, sigma^2 elsewhere:
//   -2 log p(Y) = r2^T Q^-1 r2 + r3^2 / sigma^2 + (N - n) log sigma^2 + log det Q,
//   Q = sigma^2 I_n + R1 P R1^T,
//   theta_hat   = P R1^T Q^-1 r2,
//   Cov(theta | Y) = P - P R1^T Q^-1 R1 P,
//   RSS = |Y - Phi theta_hat|^2 = sigma^4 |Q^-1 r2|^2 + r3^2,
//   dof = tr(hat matrix) = n - sigma^2 tr(Q^-1).
// Chen and Ljung factor P = L L^T and take S1 from the QR of [[R1 L, r2], [sigma I, 0]];
// S1^T S1 = sigma^2 I + L^T R1^T R1 L has the same determinant and the same quadratic form
// (Sylvester's identity), so the figures above are theirs. Working with Q instead needs
// no factor of P at all: P (condition number up to 1e22 for SS at n = 400) is only ever
// multiplied, never factored or inverted, and Q's eigenvalues are all >= sigma^2.
// Q is factored by Cholesky; if that fails (sigma^2 negligible against R1 P R1^T), a
// growing diagonal jitter is tried, then an eigen-factor with clamped eigenvalues; the
// evaluation reports which.
//
// Cost (flops, n = order): RP = R1 P by the kernel's running sums (kernel.h), O(n^2); Q from RP, only its lower
// triangle, n^3 / 3; the Cholesky, n^3 / 3. The Cholesky is taken in reverse order,
// Q = U U^T with U upper triangular (the Cholesky of J Q J, J the exchange matrix), so that
// U^-1 R1 is upper triangular like R1: the gradient's R1^T Q^-1 R1 (tuning.cpp) then costs
// 2 n^3 / 3 instead of 2 n^3.
#pragma once

#include <Eigen/Dense>
#include <string_view>

#include "model/identification/kernel.h"
#include "model/identification/regression.h"

namespace physiod::identification {

enum class FactorStatus { cholesky, jitter, eigen };
std::string_view to_string(FactorStatus s);

// The factor of the SPD matrix Q with the operations the estimator needs.
class SpdFactor {
 public:
  explicit SpdFactor(const Eigen::MatrixXd& Q);
  FactorStatus status() const { return status_; }
  double jitter() const { return jitter_; }
  Eigen::VectorXd solve(const Eigen::VectorXd& b) const;
  // F^-1 B with Q = F F^T (F = U, upper triangular, for Cholesky), so that
  // (F^-1 B)^T (F^-1 B) = B^T Q^-1 B.
  Eigen::MatrixXd whiten(const Eigen::MatrixXd& B) const;
  // R^T Q^-1 R for upper-triangular R (the lower triangle is valid), in 2 n^3 / 3 flops
  // with a Cholesky factor (F^-1 R is then upper triangular), 2 n^3 with the eigen-factor.
  Eigen::MatrixXd whitened_gram_upper(const Eigen::MatrixXd& R) const;
  double log_det() const { return log_det_; }
  double inverse_trace() const;  // tr(Q^-1)

 private:
  bool factor(const Eigen::MatrixXd& Q_reversed);
  FactorStatus status_ = FactorStatus::cholesky;
  double jitter_ = 0.0;
  double log_det_ = 0.0;
  Eigen::MatrixXd U_;       // Cholesky: Q = U U^T, U upper triangular
  Eigen::MatrixXd V_;       // eigen fallback: Q ~ V diag(d) V^T
  Eigen::VectorXd d_;
};

struct Evaluation {
  FactorStatus factor = FactorStatus::cholesky;
  double jitter = 0.0;
  double neg2_log_marglik = 0.0;
  double rss = 0.0;
  double dof = 0.0;               // only when requested
  Eigen::VectorXd theta;          // n
  Eigen::VectorXd theta_sd;       // posterior standard deviation, only when requested
};

struct EvaluationRequest {
  bool dof = false;
  bool posterior_sd = false;
};

// The evaluation at the kernel (kind, k) and noise variance sigma2.
Evaluation evaluate(const QrData& d, KernelKind kind, const KernelParams& k, double sigma2,
                    EvaluationRequest what = {});

// Q = sigma^2 I + R1 P R1^T from RP = R1 P (R1 upper triangular), computed on and below
// the diagonal by row blocks and mirrored: n^3 / 3 flops instead of n^3.
Eigen::MatrixXd data_covariance(const Eigen::MatrixXd& R1, const Eigen::MatrixXd& RP, double sigma2);

// GCV and SURE of an evaluation (METHOD.md): GCV = RSS / (1 - dof/N)^2, SURE = RSS + 2 sigma^2 dof.
double gcv(const Evaluation& e, double n_samples);
double sure(const Evaluation& e, double sigma2);

}  // namespace physiod::identification
