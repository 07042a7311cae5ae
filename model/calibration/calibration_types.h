// The value types every tri-axial sensor calibration shares (METHOD.md section 1): the
// error model v_cal = G * v_raw + o, the static observations a calibration is fitted to,
// the local reference (gravity, geomagnetic field), and the result with its status.
//
// Units: raw vectors come in whatever unit the sensor gives (counts, g, uT, Gauss); the
// calibrated vector is in the unit of the reference magnitude: m/s^2 for the accelerometer
// (g_mps2), microtesla for the magnetometer (field_uT). G therefore carries the raw-to-
// physical scale as well as the distortion.
//
// Sign conventions (used by the I-Calibration): an accelerometer at rest reads the
// specific force, which points UP (+1 g up); the geomagnetic inclination I is positive when
// the field points below the horizontal (the northern hemisphere). So for a unit "up"
// vector u in the sensor frame and the field m: u . m = -F sin(I).
#pragma once

#include <Eigen/Dense>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "model/common/units.h"

namespace physiod::calibration {

enum class Sensor { accel, mag };
std::string_view to_string(Sensor s);

// The calibration methods. The magnitude methods fit |G v + o| = reference magnitude and
// serve either sensor (for the accelerometer they are "accel6" / "accel9", for the
// magnetometer magnitude6 is the seed's M-Calibration "mcal6"); ellipsoid9 is the general
// quadric fit refined by Levenberg-Marquardt; the I-Calibrations fit the dip between the
// calibrated accelerometer and the field (magnetometer only); combined refines I-Calibration
// with magnitude and inclination residuals jointly.
enum class Method { magnitude6, magnitude9, ellipsoid9, ical6, ical9, ical12, combined };
// The name a user types and the JSON states: accel6, accel9, mcal6, mcal9, ellipsoid9,
// ical6, ical9, ical12, combined.
std::string method_name(Method m, Sensor s);
int parameter_count(Method m);  // 6, 9, 9, 6, 9, 12, 12
// The fewest observations a method accepts (7, 10, 10, 6, 9, 12, 10). A magnitude method
// needs one more than its parameters, so that a degree of freedom is left to show the fit's
// residual: the magnitude is what it fits. An I-Calibration may be exactly determined (12
// poses for ical12, the guided design): it fits the dip, and its quality is judged on the
// magnitude, which it does not fit, so the figures stay informative without a residual
// degree of freedom. combined needs 10: two residuals per observation (24 for 12 poses
// against 12 parameters); it starts from ical9 when there are too few for ical12.
int minimum_observations(Method m);

// The condition number (of a column-scaled regressor) beyond which a solve is refused as
// ill-conditioned: at 1e8 half of double precision's 16 digits are lost to rounding and any
// noise is amplified up to that factor, so the parameters mean nothing. The 12-pose
// icosahedron gives 2 to 5 for the I-Calibrations and the ellipsoid fit, and 50 to 1e3 for
// Algorithm 1, which works in raw coordinates (more as the offset nears the field); the
// acceptance bound (acceptance.h) is tighter.
inline constexpr double kMaxConditionNumber = 1e8;

// v_cal = G * v_raw + o.
struct Calibration {
  Sensor sensor = Sensor::mag;
  Method method = Method::magnitude6;
  Eigen::Matrix3d G = Eigen::Matrix3d::Identity();
  Eigen::Vector3d o = Eigen::Vector3d::Zero();
  std::string raw_units;  // as the input stated them ("counts", "uT", "g", ...)

  Eigen::Vector3d apply(const Eigen::Vector3d& raw) const { return G * raw + o; }
};

// One static pose: the mean of the raw vectors over a still moment. gyro is the mean
// angular rate (rad/s) over the same moment (zero when there is no gyroscope).
struct Observation {
  Eigen::Vector3d accel = Eigen::Vector3d::Zero();  // raw accelerometer
  Eigen::Vector3d mag = Eigen::Vector3d::Zero();    // raw magnetometer
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();   // rad/s
};

// The local references: gravity from WGS-84 normal gravity (model/geomag/gravity.h) or
// 9.80665 m/s^2; field intensity F and inclination I from the World Magnetic Model
// (model/geomag/wmm.h) or stated by the user.
struct Reference {
  double g_mps2 = kStandardGravity_mps2;
  double field_uT = 0.0;
  double inclination_rad = 0.0;
};

enum class Status {
  ok,
  fallback,              // the asked method was ill-conditioned; another one ran (see message)
  ill_conditioned,       // refused: the data cannot determine the parameters
  too_few_observations,  // fewer observations than parameters (+ margin)
  invalid_input,         // NaN / infinite values, a zero reference, wrong sensor
  not_converged,         // an iteration did not converge; the last estimate is reported
};
std::string_view to_string(Status s);

// The inverse of method_name: accel6/mcal6 -> magnitude6, accel9/mcal9 -> magnitude9, and the
// other names as they are. nullopt for any other word ("auto" included: the caller decides).
std::optional<Method> method_from_name(std::string_view name);

// Dispersion figures of a normalised magnitude h_i (seed tables 3.1 and 3.2; METHOD.md
// section 1). For "after" h_i = |v_cal_i| / reference, for "before" h_i = |v_raw_i| /
// mean_j |v_raw_j|; all dimensionless.
//   range = max - min; sd = the sample standard deviation (divisor n - 1, 0 for n < 2);
//   quartile_difference = 75th - 25th percentile, each by linear interpolation between the
//     order statistics (Hyndman and Fan 1996 type 7, R's default);
//   mad = mean |h_i - mean(h)|: the mean absolute deviation, dispersion only;
//   mav = mean |h_i - 1|: the mean absolute value of the deviation from the baseline 1,
//     bias and dispersion together (mad measures the spread about the sample's own mean,
//     mav also the offset of that mean from 1; the seed's table 3.2 has MAD < MAV in both
//     columns, consistent with this reading);
//   mean = mean(h) (not in the seed's tables; the acceptance check of the I-Calibrations
//     reads it).
struct MagnitudeStats {
  double max = 0.0;
  double min = 0.0;
  double range = 0.0;
  double sd = 0.0;
  double quartile_difference = 0.0;
  double mad = 0.0;
  double mav = 0.0;
  double mean = 0.0;
  int n = 0;
};

// How good a calibration is (model/calibration/quality.h computes it, acceptance.h judges it).
struct Quality {
  MagnitudeStats before;  // raw magnitudes normalised by their own mean
  MagnitudeStats after;   // calibrated magnitudes / reference
  double residual_rms = 0.0;  // rms of |v_cal| - reference, in uT or m/s^2
  // Magnetometer with an accelerometer: the measured dip after calibration,
  // asin(-u . m_cal / |m_cal|) with u the calibrated unit up vector, minus the reference
  // dip, in degrees. 0 for an accelerometer calibration (there is no dip).
  double inclination_error_mean_deg = 0.0;
  double inclination_error_rms_deg = 0.0;
  // When the true calibrated field is given (simulations): the rms heading error of a
  // tilt-compensated compass, degrees (model/calibration/quality.h).
  std::optional<double> heading_rms_deg;
  // 2-norm condition number of the column-scaled regressor of the solve (for the
  // Levenberg-Marquardt methods: of the column-scaled Jacobian at the solution).
  double condition_number = 0.0;
  // mean |v_raw_i - c| in raw units, c = -G^-1 o the fitted centre in raw coordinates: the
  // field strength the sensor saw, which the acceptance check compares with the reference
  // when the raw units are physical ("uT", "g", "m/s^2", ...).
  double raw_field_mean = 0.0;
  bool accepted = false;
  std::vector<std::string> failures;  // acceptance failures, each a sentence a coach can act on
};

struct CalibrationResult {
  Status status = Status::invalid_input;
  std::string message;
  // The method asked for (calibrate_magnetometer's auto asks for combined); a fallback
  // states the method that ran in calibration.method.
  Method requested = Method::magnitude6;
  Calibration calibration;
  Quality quality;  // filled for ok and fallback results
  int iterations = 0;  // Algorithm 1's or Levenberg-Marquardt's count; 1 for one linear solve
};

}  // namespace physiod::calibration
