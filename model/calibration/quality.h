// Quality figures of a calibration (METHOD.md section 1, "Quality figures"; seed tables
// 3.1 to 3.3): dispersion of the normalised magnitude, the inclination (dip) error, the
// heading error of a tilt-compensated compass, and the condition number of a solve, with
// the column-scaled least-squares solve every linear calibration uses.
//
// Definitions (angles in degrees unless the name says rad):
//  - the unit up vector of an observation is u = a / |a| with a the calibrated
//    acceleration (the specific force points up at rest; calibration_types.h);
//  - measured dip = asin(-u . m / |m|) for the calibrated field m; the inclination error
//    is measured dip - reference dip;
//  - heading error: per observation, the signed angle about u from the horizontal
//    component of the true field, t - (t . u) u, to that of the calibrated field,
//    m - (m . u) u (both in the sensor frame; positive counter-clockwise seen from above,
//    i.e. right-handed about up). This is the heading error a tilt-compensated compass
//    built on this calibration would make, and it needs no choice of a body axis.
#pragma once

#include <string>

#include <Eigen/Dense>
#include <span>

#include "model/calibration/calibration_types.h"

namespace physiod::calibration {

// A fit result (any struct with status and message members) that refuses, with the reason.
template <class Fit>
Fit refusal(Status s, std::string message) {
  Fit f;
  f.status = s;
  f.message = std::move(message);
  return f;
}

// Least squares X x = y by the SVD of X with each column scaled to unit 2-norm (the scaling
// makes the condition number independent of the units of the columns: uT and uT^2, counts
// and unit vectors). condition_number = largest / smallest singular value of the scaled X;
// infinite when a column is zero or the scaled X is rank deficient (x is then the minimum-
// norm solution, only for messages).
struct ScaledLeastSquares {
  Eigen::VectorXd x;
  double condition_number = 0.0;
};
ScaledLeastSquares scaled_least_squares(const Eigen::MatrixXd& x, const Eigen::VectorXd& y);
double scaled_condition_number(const Eigen::MatrixXd& x);

// How well a set of directions covers 3-D: the smallest singular value of the stacked unit
// vectors over sqrt(n), i.e. the rms component along the least covered direction (0 for
// directions in a plane, 1/sqrt(3) = 0.58 for an even spread; zero vectors count as 0).
double direction_spread(std::span<const Eigen::Vector3d> v);

// The figures of calibration_types.h (MagnitudeStats) of the values h; all zero for none.
MagnitudeStats magnitude_stats(std::span<const double> h);

double measured_dip_rad(const Eigen::Vector3d& accel_calibrated, const Eigen::Vector3d& mag_calibrated);

struct InclinationErrors {
  double mean_deg = 0.0;
  double rms_deg = 0.0;
};
// Over the observations (the spans have one entry each, same length).
InclinationErrors inclination_errors(std::span<const Eigen::Vector3d> accel_calibrated,
                                     std::span<const Eigen::Vector3d> mag_calibrated, double reference_inclination_rad);

// The heading error of one observation (radians, in (-pi, pi]); 0 when either horizontal
// component vanishes (a vertical field has no heading, and one close to vertical an
// unreliable one: the figure is meant for dips well away from 90 deg).
double heading_error_rad(const Eigen::Vector3d& accel_calibrated, const Eigen::Vector3d& mag_calibrated,
                         const Eigen::Vector3d& mag_true);
double heading_rms_deg(std::span<const Eigen::Vector3d> accel_calibrated, std::span<const Eigen::Vector3d> mag_calibrated,
                       std::span<const Eigen::Vector3d> mag_true);

// The magnitude part of a Quality: before (|raw| / mean |raw|), after (|G raw + o| /
// reference), residual_rms (of |G raw + o| - reference, reference units) and
// raw_field_mean (mean |raw - c|, c = -G^-1 o; 0 when G is singular).
Quality magnitude_quality(std::span<const Eigen::Vector3d> raw, const Calibration& calibration,
                          double reference_magnitude);

}  // namespace physiod::calibration
