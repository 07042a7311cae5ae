// Marginal likelihood and regularised estimate from the compressed FIR problem.
#include "model/identification/marginal_likelihood.h"

#include <cmath>

namespace physiod::identification {

std::string_view to_string(FactorStatus s) {
  switch (s) {
    case FactorStatus::cholesky: return "cholesky";
    case FactorStatus::jitter: return "cholesky with jitter";
    case FactorStatus::eigen: return "eigen-factor";
  }
  return "?";
}

namespace {

// Block size of the blocked triangular products: large enough for Eigen's GEMM kernels to
// run at speed, small enough that little is computed above the diagonal.
constexpr Eigen::Index kBlock = 128;

}  // namespace

Eigen::MatrixXd data_covariance(const Eigen::MatrixXd& R1, const Eigen::MatrixXd& RP, double sigma2) {
  const Eigen::Index n = R1.rows();
  Eigen::MatrixXd Q(n, n);
  // For i >= j: Q_ij = sum_{k >= i} R1_ik RP_jk (R1_ik = 0 for k < i). Row block [i0, i1)
  // needs columns 0 .. i1 - 1 and k from i0.
  for (Eigen::Index i0 = 0; i0 < n; i0 += kBlock) {
    const Eigen::Index b = std::min(kBlock, n - i0), i1 = i0 + b;
    Q.block(i0, 0, b, i1).noalias() = R1.block(i0, i0, b, n - i0) * RP.block(0, i0, i1, n - i0).transpose();
  }
  Q.triangularView<Eigen::StrictlyUpper>() = Q.transpose();
  Q.diagonal().array() += sigma2;
  return Q;
}

bool SpdFactor::factor(const Eigen::MatrixXd& Q_reversed) {
  // LLT of J Q J = L L^T gives Q = (J L J)(J L J)^T, and J L J is upper triangular.
  const Eigen::LLT<Eigen::MatrixXd> llt(Q_reversed);
  if (llt.info() != Eigen::Success) return false;
  const auto diag = llt.matrixLLT().diagonal();
  if (!((diag.array() > 0.0).all() && diag.allFinite())) return false;
  U_ = llt.matrixL().toDenseMatrix().reverse();
  log_det_ = 2.0 * diag.array().log().sum();
  return true;
}

SpdFactor::SpdFactor(const Eigen::MatrixXd& Q) {
  Eigen::MatrixXd Qr = Q.reverse();
  bool ok = factor(Qr);
  if (!ok) {
    const double scale = Q.diagonal().cwiseAbs().maxCoeff();
    status_ = FactorStatus::jitter;
    for (double rel = 1e-12; rel <= 1e-6 && !ok; rel *= 100.0) {
      Qr.diagonal().array() += rel * scale - jitter_;
      jitter_ = rel * scale;
      ok = factor(Qr);
    }
  }
  if (ok) return;
  status_ = FactorStatus::eigen;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Q);
  V_ = es.eigenvectors();
  const double floor = std::max(1e-300, 1e-12 * es.eigenvalues().cwiseAbs().maxCoeff());
  d_ = es.eigenvalues().cwiseMax(floor);
  log_det_ = d_.array().log().sum();
}

Eigen::VectorXd SpdFactor::solve(const Eigen::VectorXd& b) const {
  if (status_ != FactorStatus::eigen) {
    const auto U = U_.triangularView<Eigen::Upper>();
    return U.transpose().solve(U.solve(b));
  }
  return V_ * (V_.transpose() * b).cwiseQuotient(d_);
}

Eigen::MatrixXd SpdFactor::whiten(const Eigen::MatrixXd& B) const {
  if (status_ != FactorStatus::eigen) return U_.triangularView<Eigen::Upper>().solve(B);
  return d_.cwiseSqrt().cwiseInverse().asDiagonal() * (V_.transpose() * B);
}

Eigen::MatrixXd SpdFactor::whitened_gram_upper(const Eigen::MatrixXd& R) const {
  const Eigen::Index n = R.rows();
  Eigen::MatrixXd W = Eigen::MatrixXd::Zero(n, n);
  if (status_ == FactorStatus::eigen) {
    W.selfadjointView<Eigen::Lower>().rankUpdate(whiten(R).transpose());
    return W;
  }
  // X = U^-1 R is upper triangular: column block [j0, j1) has rows 0 .. j1 - 1 only, and
  // needs only U's leading j1 x j1 block (R is stored with zeros below its diagonal).
  Eigen::MatrixXd X = Eigen::MatrixXd::Zero(n, n);
  for (Eigen::Index j0 = 0; j0 < n; j0 += kBlock) {
    const Eigen::Index b = std::min(kBlock, n - j0), j1 = j0 + b;
    X.block(0, j0, j1, b) = R.block(0, j0, j1, b);
    U_.topLeftCorner(j1, j1).triangularView<Eigen::Upper>().solveInPlace(X.block(0, j0, j1, b));
  }
  // W = X^T X = sum over row blocks K of X[K, :]^T X[K, :], and X[K, :] is zero left of K.
  for (Eigen::Index k0 = 0; k0 < n; k0 += kBlock) {
    const Eigen::Index b = std::min(kBlock, n - k0);
    W.bottomRightCorner(n - k0, n - k0).selfadjointView<Eigen::Lower>().rankUpdate(
        X.block(k0, k0, b, n - k0).transpose());
  }
  return W;
}

double SpdFactor::inverse_trace() const {
  if (status_ == FactorStatus::eigen) return d_.cwiseInverse().sum();
  // tr(Q^-1) = |U^-1|_F^2, and U^-1 is upper triangular.
  const Eigen::Index n = U_.rows();
  Eigen::MatrixXd Uinv = Eigen::MatrixXd::Identity(n, n);
  U_.triangularView<Eigen::Upper>().solveInPlace(Uinv);
  return Uinv.triangularView<Eigen::Upper>().toDenseMatrix().squaredNorm();
}

Evaluation evaluate(const QrData& d, KernelKind kind, const KernelParams& k, double sigma2, EvaluationRequest what) {
  const Eigen::Index n = d.R1.rows();
  // RP = R1 P; Q = R1 P R1^T + sigma^2 I = R1 (RP)^T + sigma^2 I (P symmetric).
  const Eigen::MatrixXd RP = times_kernel(d.R1, kind, k);
  const SpdFactor f(data_covariance(d.R1, RP, sigma2));

  Evaluation e;
  e.factor = f.status();
  e.jitter = f.jitter();
  const Eigen::VectorXd v = f.solve(d.r2);
  const double quad = d.r2.dot(v);
  e.neg2_log_marglik = quad + d.r3 * d.r3 / sigma2 + (d.n_samples - static_cast<double>(n)) * std::log(sigma2) +
                       f.log_det();
  e.theta.noalias() = RP.transpose() * v;
  e.rss = sigma2 * sigma2 * v.squaredNorm() + d.r3 * d.r3;
  if (what.dof) e.dof = static_cast<double>(n) - sigma2 * f.inverse_trace();
  if (what.posterior_sd) {
    const Eigen::MatrixXd B = f.whiten(RP);  // Cov = P - B^T B
    e.theta_sd = (kernel_matrix(kind, k, static_cast<int>(n)).diagonal() - B.colwise().squaredNorm().transpose()).cwiseMax(0.0).cwiseSqrt();
  }
  return e;
}

double gcv(const Evaluation& e, double n_samples) {
  const double r = 1.0 - e.dof / n_samples;
  return e.rss / (r * r);
}

double sure(const Evaluation& e, double sigma2) { return e.rss + 2.0 * sigma2 * e.dof; }

}  // namespace physiod::identification
