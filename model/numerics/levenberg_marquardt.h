// A small Levenberg-Marquardt least-squares solver for a handful of parameters (the
// kinetics models have 3, a sensor calibration up to 12): minimises |r(x)|^2 / 2 given the
// residuals and their Jacobian.
// Marquardt's scaling (the damping is mu * diag(J^T J), so parameters of very different
// magnitudes, ml/min and seconds, are damped alike; Marquardt 1963, SIAM J. Appl. Math.
// 11(2)) with Nielsen's damping update (Madsen, Nielsen and Tingleff 2004, "Methods for
// non-linear least squares problems", IMM DTU, eq. 3.16 and algorithm 3.16).
#pragma once

#include <Eigen/Dense>
#include <functional>
#include <string>

namespace physiod::numerics {

// Fills the residuals r (m values) and the Jacobian J (m x p, dr_i / dx_j) at x. Returns
// false when x is outside the model's domain (e.g. a time constant <= 0): that step is
// refused and the damping raised.
using ResidualFunction = std::function<bool(const Eigen::VectorXd& x, Eigen::VectorXd& r, Eigen::MatrixXd& jacobian)>;

struct LmOptions {
  int max_iterations = 500;
  // Converged when the step is below step_tolerance * (|x| + step_tolerance), or when
  // every column of J is within gradient_tolerance of orthogonal to r (MINPACK's gtol:
  // |J_j^T r| / (|J_j| |r|), a scale-free test).
  double step_tolerance = 1e-10;
  double gradient_tolerance = 1e-10;
  double initial_damping = 1e-3;  // mu at the start, relative to diag(J^T J)
};

enum class LmStatus { converged, max_iterations, bad_start, stalled };

struct LmResult {
  LmStatus status = LmStatus::bad_start;
  std::string message;
  Eigen::VectorXd x;          // the last accepted point
  Eigen::VectorXd residual;   // r(x)
  Eigen::MatrixXd jacobian;   // J(x)
  double rss = 0.0;           // |r(x)|^2
  int iterations = 0;         // steps tried (accepted or not)
};

LmResult levenberg_marquardt(const ResidualFunction& f, const Eigen::VectorXd& x0, const LmOptions& options = {});

}  // namespace physiod::numerics
