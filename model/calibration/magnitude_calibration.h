// Magnitude-based calibration of a tri-axial sensor at rest (METHOD.md section 1; seed
// section 3.2.1, Algorithm 1 and eq. 3.2 to 3.10; the seed's ref. [107] for the
// accelerometer): |v_cal| = reference magnitude for every observation, with the seed's
// model v_cal = G (v_raw + O), reported in the project's convention v_cal = G v_raw + o,
// o = G O.
//
// magnitude6 (the seed's M-Calibration, "mcal6" / "accel6"), G = diag(G_x, G_y, G_z):
//   R^2 = sum_j (2 G_j^2 O_j v_j + G_j^2 v_j^2) + gamma,   gamma = sum_j G_j^2 O_j^2 (eq. 3.3, 3.4)
//   regressor [v_x v_y v_z v_x^2 v_y^2 v_z^2] (eq. 3.6) for beta = (2 G_j^2 O_j, G_j^2) (eq. 3.5),
//   y = R^2 (the reference sets the scale). Algorithm 1: gamma = 0; solve beta with gamma
//   fixed (eq. 3.8); G_j = sqrt(beta_jj), O_j = beta_j / (2 beta_jj), gamma = sum G_j^2 O_j^2
//   (eq. 3.9); repeat until gamma changes by less than the tolerance; the final beta is the
//   solve with the last gamma (eq. 3.10).
// magnitude9 ("mcal9" / "accel9"), the same iteration for a symmetric A = G^T G:
//   |G (v + O)|^2 = v^T A v + 2 O^T A v + O^T A O, regressor
//   [v_x^2 v_y^2 v_z^2 2v_xv_y 2v_xv_z 2v_yv_z v_x v_y v_z] for (A_xx A_yy A_zz A_xy A_xz A_yz,
//   b = 2 A O), gamma = O^T A O, G = the symmetric positive square root of A. A magnitude
//   fit determines G only up to a rotation on the left; the symmetric root is the choice
//   with no rotation. Refused (ill_conditioned) when A is not positive definite.
// The least squares are solved by the SVD of the column-scaled regressor (never the normal
// equations); condition_number is that matrix's.
//
// Convergence (worked out for this implementation; not in the seed). The right-hand side
// y = R^2 1 is constant, so with c = X^+ 1 (the least-squares solution of X c = 1) every
// solve of Algorithm 1 is beta(gamma) = (R^2 - gamma) c: a rescaling of c. The offset O is
// the same at every step (O = A^-1 b / 2 is invariant to the scale of beta) and the update
// of eq. 3.9 is exactly linear, gamma' = (R^2 - gamma) gamma_c with gamma_c = gamma(c) =
// b_c^T A_c^-1 b_c / 4, with or without noise. Hence
//  - the iteration contracts by |gamma_c| = |o|^2 / (R^2 - |o|^2) per step (o = G O, the
//    offset in calibrated units): fast for an accelerometer (offset 0.1 g: 0.01 per step),
//    slow as |o| nears R / sqrt(2) and divergent beyond; for |o| > R the first solve already
//    gives a negative A (a hard-iron offset of the order of the Earth's field is common);
//  - its fixed point is gamma* = R^2 gamma_c / (1 + gamma_c), beta* = R^2 c / (1 + gamma_c).
// So the plain iteration runs (and is reported) when it converges (A_c positive definite,
// gamma_c < 1, within max_iterations); otherwise the fixed point is taken in closed form, the
// same estimate, and the message says so. No nonlinear polish is applied: the reported
// estimate is the seed's method (ellipsoid9 is the refined fit).
// A limitation of the method itself: X c = 1 is the algebraic quadric fit with its constant
// term normalised, in raw coordinates, which is ill-posed when the raw origin lies on or
// near the data ellipsoid, i.e. |o| close to R (then X beta = 0 has a solution: the
// regressor is near singular). Measured on 12 poses at 0.5 % noise, |o| = 0.999 R gave a
// magnitude SD of 6.6 % (condition number 1.2e3) where ellipsoid9, which centres the data
// first, gave 0.3 %. The condition number and the acceptance's spread bound show it.
//
// Units: raw in the sensor's units (counts, g, uT, ...), reference_magnitude in the
// calibrated unit (m/s^2 or uT); G converts raw to calibrated, o is in calibrated units.
#pragma once

#include <Eigen/Dense>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "model/calibration/calibration_types.h"

namespace physiod::calibration {

struct MagnitudeOptions {
  int max_iterations = 100;
  // Converged when gamma changes by at most gamma_tolerance * reference^2 (gamma is a squared
  // magnitude, so this is a relative tolerance on it).
  double gamma_tolerance = 1e-12;
  double max_condition_number = kMaxConditionNumber;
};

struct MagnitudeFit {
  Status status = Status::invalid_input;
  std::string message;
  Calibration calibration;
  int iterations = 0;             // Algorithm 1's gamma updates (0: the closed form was used)
  bool closed_form = false;       // the fixed point was computed, not iterated to
  double contraction = 0.0;       // gamma_c: the iteration's ratio of successive changes
  double condition_number = 0.0;  // of the column-scaled regressor
  std::vector<double> gamma_history;  // gamma after each update (the seed's fig. 3.8)
};

MagnitudeFit calibrate_magnitude(std::span<const Eigen::Vector3d> raw, double reference_magnitude, Sensor sensor,
                                 Method method, const MagnitudeOptions& options = {});

// The symmetric positive definite square root of a symmetric matrix (by its eigen-
// decomposition); nullopt when a is not positive definite (an eigenvalue <= 0 or not finite).
std::optional<Eigen::Matrix3d> symmetric_sqrt(const Eigen::Matrix3d& a);

}  // namespace physiod::calibration
