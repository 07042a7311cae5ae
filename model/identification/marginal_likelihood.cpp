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

bool usable(const Eigen::LLT<Eigen::MatrixXd>& llt) {
  if (llt.info() != Eigen::Success) return false;
  const auto diag = llt.matrixLLT().diagonal();
  return (diag.array() > 0.0).all() && diag.allFinite();
}

}  // namespace

SpdFactor::SpdFactor(const Eigen::MatrixXd& Q) {
  llt_.compute(Q);
  if (!usable(llt_)) {
    const double scale = Q.diagonal().cwiseAbs().maxCoeff();
    for (double rel = 1e-12; rel <= 1e-6 && !usable(llt_); rel *= 100.0) {
      jitter_ = rel * scale;
      Eigen::MatrixXd Qj = Q;
      Qj.diagonal().array() += jitter_;
      llt_.compute(Qj);
      status_ = FactorStatus::jitter;
    }
  }
  if (usable(llt_)) {
    log_det_ = 2.0 * llt_.matrixLLT().diagonal().array().log().sum();
    return;
  }
  status_ = FactorStatus::eigen;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Q);
  V_ = es.eigenvectors();
  const double floor = std::max(1e-300, 1e-12 * es.eigenvalues().cwiseAbs().maxCoeff());
  d_ = es.eigenvalues().cwiseMax(floor);
  log_det_ = d_.array().log().sum();
}

Eigen::VectorXd SpdFactor::solve(const Eigen::VectorXd& b) const {
  if (status_ != FactorStatus::eigen) return llt_.solve(b);
  return V_ * (V_.transpose() * b).cwiseQuotient(d_);
}

Eigen::MatrixXd SpdFactor::whiten(const Eigen::MatrixXd& B) const {
  if (status_ != FactorStatus::eigen) return llt_.matrixL().solve(B);
  return d_.cwiseSqrt().cwiseInverse().asDiagonal() * (V_.transpose() * B);
}

double SpdFactor::inverse_trace() const {
  if (status_ == FactorStatus::eigen) return d_.cwiseInverse().sum();
  const Eigen::Index n = llt_.matrixLLT().rows();
  const Eigen::MatrixXd Linv = llt_.matrixL().solve(Eigen::MatrixXd::Identity(n, n));
  return Linv.squaredNorm();
}

Evaluation evaluate(const QrData& d, const Eigen::MatrixXd& P, double sigma2, EvaluationRequest what) {
  const Eigen::Index n = d.R1.rows();
  const auto R1 = d.R1.triangularView<Eigen::Upper>();
  // RP = R1 P; Q = R1 P R1^T + sigma^2 I = R1 (RP)^T + sigma^2 I (P symmetric).
  Eigen::MatrixXd RP(n, n);
  RP.noalias() = R1 * P;
  Eigen::MatrixXd Q(n, n);
  Q.noalias() = R1 * RP.transpose();
  Q.diagonal().array() += sigma2;
  const SpdFactor f(Q);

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
    e.theta_sd = (P.diagonal() - B.colwise().squaredNorm().transpose()).cwiseMax(0.0).cwiseSqrt();
  }
  return e;
}

double gcv(const Evaluation& e, double n_samples) {
  const double r = 1.0 - e.dof / n_samples;
  return e.rss / (r * r);
}

double sure(const Evaluation& e, double sigma2) { return e.rss + 2.0 * sigma2 * e.dof; }

}  // namespace physiod::identification
