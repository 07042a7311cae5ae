// Inclination-based calibration of a magnetometer (the seed's I-Calibration, section 3.2.2,
// eq. 3.11 to 3.30, with METHOD.md section 1's corrections) and its combined refinement.
//
// Gravity and the local field keep a fixed angle: for each static observation, with u_i the
// unit UP vector (the calibrated acceleration normalised; calibration_types.h) and m_i the raw
// magnetometer vector,
//     u_i . (G m_i + o) = L,   L = -F sin(I)   (F = ref.field_uT, I = ref.inclination_rad),
// the seed's eq. 3.16 / 3.26 with the sign of this project's conventions (the seed's
// L = |A| |M| cos(pi/2 - theta) for a gravity vector pointing down). One linear least-squares
// solve, no iteration:
//   ical6  (seed eq. 3.17): G diagonal, unknowns (o_x, G_x, o_y, G_y, o_z, G_z), columns
//          [u_x, u_x m_x, u_y, u_y m_y, u_z, u_z m_z];
//   ical9  (seed eq. 3.27 with METHOD's correction, exactly 9 unknowns): G symmetric, columns
//          [u_x m_x, u_x, u_y m_y, u_y, u_z m_z, u_z, u_x m_y + u_y m_x, u_x m_z + u_z m_x,
//           u_y m_z + u_z m_y] for (G_xx, o_x, G_yy, o_y, G_zz, o_z, G_xy, G_xz, G_yz);
//   ical12 G full: columns u_r m_c for r, c in x, y, z (G_rc), then u_r (o_r). A full G also
//          absorbs a rotation of the magnetometer frame relative to the accelerometer frame
//          (the seed's "tolerance angle", section 3.3.2); a diagonal or symmetric G cannot.
// The magnetometer vectors are centred on their mean and scaled to unit rms radius first (an
// exact reparameterisation: G m + o = (s G) w + (G mean + o), with the same diagonal /
// symmetric / full structure, so the least-squares solution is unchanged), and the solve is
// by the SVD of the column-scaled regressor. condition_number is that matrix's: it measures
// how well the poses determine the parameters, not the size of the raw offset.
//
// Refusals (Status::ill_conditioned, with the figures in the message):
//  - |sin I| < kMinAbsSinInclination: near the magnetic equator L -> 0 and the equation
//    carries almost no scale information; use a magnitude calibration instead;
//  - the up vectors do not span 3-D (the rms component of the u_i along their least covered
//    direction, sigma_min(U) / sqrt(n), below kMinUpSpread; an even spread gives 0.58);
//  - the condition number above kMaxConditionNumber.
// The I-equation constrains only the vertical component of the calibrated field, so the
// scale of the horizontal component is weakly determined for some pose sets; combined fixes
// that:
//   combined: from the ical12 estimate (ical9 when ical12 has too few observations or is
//   ill-conditioned; the ellipsoid fit when both are), Levenberg-Marquardt on the 12
//   parameters of a full G and o with two dimensionless residuals per observation,
//       (|G m_i + o| - F) / F   and   u_i . (G m_i + o) / |G m_i + o| + sin I
//   (the relative magnitude error and the sine of the dip error): the seed's future work,
//   METHOD.md's "combined refinement".
// Units: accel_calibrated in any unit (only its direction is used), mag_raw in the sensor's
// units; G converts to uT, o in uT.
#pragma once

#include <Eigen/Dense>
#include <optional>
#include <span>
#include <string>

#include "model/calibration/calibration_types.h"
#include "model/numerics/levenberg_marquardt.h"

namespace physiod::calibration {

// |sin I| below 0.2 (|I| < 11.5 deg): L is under a fifth of F, so the scale information of
// each equation is that small against its noise; the magnetic equator region.
inline constexpr double kMinAbsSinInclination = 0.2;
// 0.1: the poses tilt less than about 6 deg away from a plane (or a line) of up directions.
inline constexpr double kMinUpSpread = 0.1;

struct InclinationOptions {
  double min_abs_sin_inclination = kMinAbsSinInclination;
  double min_up_spread = kMinUpSpread;
  double max_condition_number = kMaxConditionNumber;
  numerics::LmOptions lm;  // combined
};

struct InclinationFit {
  Status status = Status::invalid_input;
  std::string message;
  Calibration calibration;
  double condition_number = 0.0;  // linear: the scaled regressor's; combined: the scaled Jacobian's at the solution
  int iterations = 0;             // 1 for a linear solve; combined: Levenberg-Marquardt's
  Method start = Method::ical12;  // combined: the estimate it started from
};

// The refusal of a pose set whose up directions do not span 3-D (quality.h's
// direction_spread below min_up_spread), with the condition number of the solve when there
// is one; also used by calibrate.h for the magnitude methods.
std::string poses_too_alike_message(double spread, double min_up_spread, std::optional<double> condition_number);

// method: ical6, ical9, ical12 or combined. The spans have one entry per observation.
InclinationFit calibrate_inclination(std::span<const Eigen::Vector3d> accel_calibrated,
                                     std::span<const Eigen::Vector3d> mag_raw, const Reference& ref, Method method,
                                     const InclinationOptions& options = {});

}  // namespace physiod::calibration
