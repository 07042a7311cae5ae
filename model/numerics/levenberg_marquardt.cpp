// Levenberg-Marquardt with Marquardt scaling and Nielsen's damping update (see the header).
#include "model/numerics/levenberg_marquardt.h"

#include <algorithm>
#include <cmath>

namespace physiod::numerics {
namespace {

bool finite(const Eigen::VectorXd& r, const Eigen::MatrixXd& j) { return r.allFinite() && j.allFinite(); }

// MINPACK's gtol test: the largest cosine between r and a column of J.
double gradient_cosine(const Eigen::MatrixXd& j, const Eigen::VectorXd& r) {
  const double rn = r.norm();
  if (rn == 0.0) return 0.0;
  double worst = 0.0;
  for (Eigen::Index c = 0; c < j.cols(); ++c) {
    const double cn = j.col(c).norm();
    if (cn > 0.0) worst = std::max(worst, std::abs(j.col(c).dot(r)) / (cn * rn));
  }
  return worst;
}

}  // namespace

LmResult levenberg_marquardt(const ResidualFunction& f, const Eigen::VectorXd& x0, const LmOptions& o) {
  LmResult res;
  res.x = x0;
  if (!f(res.x, res.residual, res.jacobian) || !finite(res.residual, res.jacobian)) {
    res.status = LmStatus::bad_start;
    res.message = "the starting point is outside the model's domain or gives non-finite residuals";
    return res;
  }
  res.rss = res.residual.squaredNorm();
  const Eigen::Index p = x0.size();

  Eigen::MatrixXd a = res.jacobian.transpose() * res.jacobian;
  Eigen::VectorXd g = res.jacobian.transpose() * res.residual;
  double mu = o.initial_damping;
  double nu = 2.0;
  Eigen::VectorXd r_new;
  Eigen::MatrixXd j_new;

  for (res.iterations = 0; res.iterations < o.max_iterations;) {
    if (gradient_cosine(res.jacobian, res.residual) <= o.gradient_tolerance) {
      res.status = LmStatus::converged;
      return res;
    }
    // Marquardt's scaling: damp each parameter by its own curvature. A parameter with no
    // influence at all (a zero column) gets the largest curvature as its scale, so the
    // system stays solvable and the step leaves that parameter nearly alone.
    Eigen::VectorXd scale = a.diagonal();
    const double max_scale = scale.maxCoeff();
    if (!(max_scale > 0.0)) {
      res.status = LmStatus::stalled;
      res.message = "the Jacobian is zero: the residuals do not depend on the parameters";
      return res;
    }
    for (Eigen::Index k = 0; k < p; ++k) scale(k) = std::max(scale(k), 1e-12 * max_scale);

    Eigen::MatrixXd damped = a;
    damped.diagonal() += mu * scale;
    const Eigen::VectorXd h = damped.ldlt().solve(-g);
    ++res.iterations;
    if (!h.allFinite()) {
      mu *= nu;
      nu *= 2.0;
      continue;
    }
    if (h.norm() <= o.step_tolerance * (res.x.norm() + o.step_tolerance)) {
      res.status = LmStatus::converged;
      return res;
    }
    const Eigen::VectorXd x_new = res.x + h;
    const bool inside = f(x_new, r_new, j_new) && finite(r_new, j_new);
    const double rss_new = inside ? r_new.squaredNorm() : HUGE_VAL;
    // Gain ratio: actual over predicted decrease of |r|^2 / 2 (the prediction of the
    // damped linear model, h^T (mu D h - g) / 2).
    const double predicted = 0.5 * h.dot(mu * scale.cwiseProduct(h) - g);
    const double rho = (0.5 * (res.rss - rss_new)) / predicted;
    if (inside && predicted > 0.0 && rho > 0.0) {
      res.x = x_new;
      res.residual = r_new;
      res.jacobian = j_new;
      res.rss = rss_new;
      a = res.jacobian.transpose() * res.jacobian;
      g = res.jacobian.transpose() * res.residual;
      mu *= std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * rho - 1.0, 3));
      nu = 2.0;
    } else {
      mu *= nu;
      nu *= 2.0;
      if (!std::isfinite(mu)) {
        res.status = LmStatus::stalled;
        res.message = "no step reduces the residuals (damping overflowed)";
        return res;
      }
    }
  }
  res.status = LmStatus::max_iterations;
  res.message = "no convergence in " + std::to_string(o.max_iterations) + " iterations";
  return res;
}

}  // namespace physiod::numerics
