// BFGS (Nocedal and Wright, Numerical Optimization, algorithm 6.1 with backtracking)
// and Nelder-Mead (Lagarias et al. 1998 coefficients).
#include "model/identification/optimize.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

namespace physiod::identification {

MinimizeResult minimize_bfgs(const CostWithGradient& f, const Eigen::VectorXd& x0, const MinimizeOptions& o) {
  const Eigen::Index p = x0.size();
  MinimizeResult r;
  r.x = x0;
  Eigen::VectorXd g(p);
  r.value = f(r.x, g);
  r.evaluations = 1;
  if (!std::isfinite(r.value)) return r;
  Eigen::MatrixXd H = Eigen::MatrixXd::Identity(p, p);  // inverse Hessian estimate
  bool scaled = false;
  for (r.iterations = 0; r.iterations < o.max_iterations; ++r.iterations) {
    if (g.cwiseAbs().maxCoeff() < o.gradient_tolerance) {
      r.converged = true;
      break;
    }
    Eigen::VectorXd d = -H * g;
    if (d.dot(g) >= 0) {  // not a descent direction: restart from steepest descent
      H.setIdentity();
      d = -g;
    }
    // Until the curvature is known, take a short first step: the z coordinates are logs
    // and logits, where a unit step is already a large change.
    const double limit = scaled ? o.max_step : o.first_step;
    if (const double len = d.norm(); len > limit) d *= limit / len;
    double t = 1.0;
    Eigen::VectorXd x_new, g_new(p);
    double v_new = 0.0;
    bool accepted = false;
    for (int k = 0; k < 30; ++k, t *= 0.5) {
      x_new = r.x + t * d;
      v_new = f(x_new, g_new);
      ++r.evaluations;
      if (std::isfinite(v_new) && v_new <= r.value + 1e-4 * t * g.dot(d)) {
        accepted = true;
        break;
      }
    }
    if (!accepted) break;
    const Eigen::VectorXd s = x_new - r.x, yv = g_new - g;
    const double change = r.value - v_new;
    r.x = x_new;
    g = g_new;
    const double old = r.value;
    r.value = v_new;
    const double sy = s.dot(yv);
    if (sy > 1e-12 * s.norm() * yv.norm()) {
      if (!scaled) {  // scale the first inverse Hessian to the observed curvature
        H *= sy / yv.squaredNorm();
        scaled = true;
      }
      const double rho = 1.0 / sy;
      const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(p, p);
      H = (I - rho * s * yv.transpose()) * H * (I - rho * yv * s.transpose()) + rho * s * s.transpose();
    }
    if (std::abs(change) <= o.value_tolerance * std::max(1.0, std::abs(old))) {
      r.converged = true;
      ++r.iterations;
      break;
    }
  }
  return r;
}

MinimizeResult minimize_nelder_mead(const Cost& f, const Eigen::VectorXd& x0, const MinimizeOptions& o) {
  const Eigen::Index p = x0.size();
  std::vector<Eigen::VectorXd> x(p + 1, x0);
  std::vector<double> v(p + 1);
  MinimizeResult r;
  auto eval = [&](const Eigen::VectorXd& at) {
    ++r.evaluations;
    const double y = f(at);
    return std::isfinite(y) ? y : std::numeric_limits<double>::infinity();
  };
  for (Eigen::Index i = 0; i < p; ++i) x[i + 1](i) += o.initial_simplex;
  for (Eigen::Index i = 0; i <= p; ++i) v[i] = eval(x[i]);
  std::vector<int> idx(p + 1);
  for (r.iterations = 0; r.iterations < o.max_iterations * 4; ++r.iterations) {
    std::iota(idx.begin(), idx.end(), 0);
    std::sort(idx.begin(), idx.end(), [&](int a, int b) { return v[a] < v[b]; });
    const int best = idx.front(), worst = idx.back(), second = idx[p - 1];
    const double spread = std::abs(v[worst] - v[best]);
    double size = 0.0;
    for (Eigen::Index i = 0; i <= p; ++i) size = std::max(size, (x[i] - x[best]).cwiseAbs().maxCoeff());
    if (spread <= o.value_tolerance * std::max(1.0, std::abs(v[best])) && size < 1e-4) {
      r.converged = true;
      break;
    }
    Eigen::VectorXd centroid = Eigen::VectorXd::Zero(p);
    for (Eigen::Index i = 0; i <= p; ++i)
      if (i != worst) centroid += x[i];
    centroid /= static_cast<double>(p);
    const Eigen::VectorXd xr = centroid + (centroid - x[worst]);
    const double vr = eval(xr);
    if (vr < v[best]) {
      const Eigen::VectorXd xe = centroid + 2.0 * (centroid - x[worst]);
      const double ve = eval(xe);
      if (ve < vr) {
        x[worst] = xe, v[worst] = ve;
      } else {
        x[worst] = xr, v[worst] = vr;
      }
    } else if (vr < v[second]) {
      x[worst] = xr, v[worst] = vr;
    } else {
      const bool outside = vr < v[worst];
      const Eigen::VectorXd xc = outside ? Eigen::VectorXd(centroid + 0.5 * (xr - centroid))
                                         : Eigen::VectorXd(centroid + 0.5 * (x[worst] - centroid));
      const double vc = eval(xc);
      if (vc < std::min(vr, v[worst])) {
        x[worst] = xc, v[worst] = vc;
      } else {
        for (Eigen::Index i = 0; i <= p; ++i) {
          if (i == best) continue;
          x[i] = x[best] + 0.5 * (x[i] - x[best]);
          v[i] = eval(x[i]);
        }
      }
    }
  }
  const auto it = std::min_element(v.begin(), v.end());
  r.x = x[static_cast<std::size_t>(it - v.begin())];
  r.value = *it;
  return r;
}

}  // namespace physiod::identification
