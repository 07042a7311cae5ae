// FIR regressor and QR compression.
#include "model/identification/regression.h"

#include <cmath>

namespace physiod::identification {

Eigen::MatrixXd fir_regressor(const Eigen::VectorXd& u, int n, Prewindow prewindow) {
  const Eigen::Index N = u.size();
  const double before = (prewindow == Prewindow::hold && N > 0) ? u(0) : 0.0;
  Eigen::MatrixXd Phi(N, n);
  for (int k = 1; k <= n; ++k)
    for (Eigen::Index t = 0; t < N; ++t) Phi(t, k - 1) = t - k >= 0 ? u(t - k) : before;
  return Phi;
}

QrData compress(const Eigen::MatrixXd& Phi, const Eigen::VectorXd& Y, double n_samples) {
  const Eigen::Index N = Phi.rows(), n = Phi.cols();
  Eigen::MatrixXd M(N, n + 1);
  M << Phi, Y;
  Eigen::HouseholderQR<Eigen::Ref<Eigen::MatrixXd>> qr(M);  // in place: M holds R above its diagonal
  QrData d;
  const Eigen::Index k = std::min(N, n + 1);
  Eigen::MatrixXd R = Eigen::MatrixXd::Zero(n + 1, n + 1);
  R.topRows(k) = M.topRows(k).triangularView<Eigen::Upper>();
  d.R1 = R.topLeftCorner(n, n);
  d.r2 = R.col(n).head(n);
  d.r3 = std::abs(R(n, n));
  d.n_samples = n_samples;
  return d;
}

double least_squares_noise_variance(const QrData& d) {
  const double dof = d.n_samples - static_cast<double>(d.R1.rows());
  return dof > 0 ? d.r3 * d.r3 / dof : std::nan("");
}

}  // namespace physiod::identification
