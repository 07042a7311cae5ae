// Ellipsoid fit of a tri-axial sensor at rest (METHOD.md section 1: "a 9-parameter
// magnitude fit is the ellipsoid fit followed by Levenberg-Marquardt refinement, as flight
// stacks do"): Method::ellipsoid9, a symmetric G (6) and an offset o (3) with |G v + o| = R.
//
// 1. Linear start: the algebraic least-squares fit of the 9-parameter quadric
//      a x^2 + b y^2 + c z^2 + 2f yz + 2g xz + 2h xy + 2p x + 2q y + 2r z = 1
//    (the general quadric of Li and Griffiths 2004, "Least squares ellipsoid specific
//    fitting", GMP'04, eq. 1, with the constant term normalised to -1 instead of their
//    4J - I^2 = 1 constraint). The normalisation is well posed only when the quadric does
//    not pass through the origin, so the data are first centred on their mean (which lies
//    inside the convex hull of points on an ellipsoid, hence inside it) and scaled to unit
//    rms radius. With Q = [[a h g] [h b f] [g f c]] and p = (p, q, r): centre c = -Q^-1 p,
//    (w - c)^T M (w - c) = 1 with M = Q / (1 + p^T Q^-1 p), which must be positive definite
//    (otherwise the quadric is not an ellipsoid: ill_conditioned). G0 = the symmetric
//    square root of M scaled to the reference, o0 = -G0 centre.
// 2. Levenberg-Marquardt (model/numerics/levenberg_marquardt.h) on the 9 parameters
//    minimising sum_i (|G v_i + o| - R)^2, the geometric magnitude residual. It runs in the
//    centred, scaled coordinates with the output in units of R, so that every parameter is
//    of order 1 whatever the raw units.
// Units: raw in the sensor's units, reference_magnitude and o in the calibrated unit.
#pragma once

#include <Eigen/Dense>
#include <span>
#include <string>

#include "model/calibration/calibration_types.h"
#include "model/numerics/levenberg_marquardt.h"

namespace physiod::calibration {

struct EllipsoidOptions {
  numerics::LmOptions lm;
  double max_condition_number = kMaxConditionNumber;  // of the linear fit's scaled regressor
};

struct EllipsoidFit {
  Status status = Status::invalid_input;
  std::string message;
  Calibration calibration;     // the refined fit
  Calibration linear;          // the algebraic start (G0, o0)
  int iterations = 0;          // Levenberg-Marquardt's
  double linear_condition_number = 0.0;  // of the column-scaled quadric regressor
  double condition_number = 0.0;         // of the column-scaled Jacobian at the solution
};

EllipsoidFit fit_ellipsoid(std::span<const Eigen::Vector3d> raw, double reference_magnitude, Sensor sensor,
                           const EllipsoidOptions& options = {});

}  // namespace physiod::calibration
