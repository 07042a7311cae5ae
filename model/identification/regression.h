// The FIR regression y(t) = sum_{k=1..n} g(k) u(t-k) + e(t) on a 1-sample grid, and its
// compression to the n-dimensional sufficient statistics of Chen and Ljung (2013):
// one Householder QR of [Phi Y] = Q [[R1, r2], [0, r3]], after which no step of the
// estimator depends on the number of samples N.
#pragma once

#include <Eigen/Dense>

namespace physiod::identification {

// What the regressor assumes about u before the first sample (METHOD.md, data handling):
// hold: u(t) = u(0) for t < 0 (the subject at rest at its first value);
// zero: u(t) = 0 for t < 0 (the same thing once the rest baseline is subtracted).
enum class Prewindow { hold, zero };

// Phi (N x n): row t holds u(t-1), ..., u(t-n).
Eigen::MatrixXd fir_regressor(const Eigen::VectorXd& u, int n, Prewindow prewindow);

// The compressed problem. For any theta: |Y - Phi theta|^2 = |r2 - R1 theta|^2 + r3^2.
struct QrData {
  Eigen::MatrixXd R1;      // n x n, upper triangular, stored with zeros below the diagonal
  Eigen::VectorXd r2;      // n
  double r3 = 0.0;         // residual norm of the least-squares fit
  double n_samples = 0.0;  // N (effective N under forgetting; N - 1 after projecting out a constant)
};

QrData compress(const Eigen::MatrixXd& Phi, const Eigen::VectorXd& Y, double n_samples);

// The least-squares noise variance r3^2 / (N - n); needs N > n.
double least_squares_noise_variance(const QrData& d);

}  // namespace physiod::identification
