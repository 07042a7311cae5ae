// Acceptance of a calibration: every bound in one place with its reason, and the failures
// as sentences a coach can act on, with the figures relative to the reference
// ("move away from metal: the field is 38 % above the expected 57.8 uT").
// calibrate_accelerometer / calibrate_magnetometer (calibrate.h) fill quality.accepted and
// quality.failures with check_acceptance.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "model/calibration/calibration_types.h"

namespace physiod::calibration {

struct AcceptanceBounds {
  // after.sd, the spread of the calibrated magnitude as a fraction of the reference. A
  // calibrated sensor held still in a uniform field shows its noise (well under 1 %, the
  // seed's calibrated SDs are 1.4 %, tables 3.1 and 3.2, with a consumer IMU held by hand);
  // above 2 % the sensor moved during the poses or the field differed between them.
  double max_magnitude_sd = 0.02;
  // rms inclination error after a magnetometer calibration, degrees. The World Magnetic
  // Model's own inclination uncertainty is about 0.2 deg, a well calibrated sensor adds well
  // under 1 deg; 3 deg means a wrong location or date, a disturbed field (steel, a car, a
  // building's rebar), or a magnetometer frame a symmetric G cannot rotate into place.
  double max_inclination_rms_deg = 3.0;
  // The I-Calibrations (and combined) fix the vertical component of the field, not its
  // magnitude, so their mean calibrated magnitude must agree with the reference: beyond
  // +-15 % the reference (location, date) or the poses are wrong.
  double max_mean_magnitude_deviation = 0.15;
  // When the raw units are physical (uT, nT, mT, gauss, mG; m/s^2, g, mg) the raw field
  // strength, mean |v_raw - c| with c the fitted centre, must match the reference within
  // +-15 %: a magnitude calibration would otherwise scale a disturbed field (metal nearby)
  // or a wrong unit / range setting silently to the reference. Sensitivity tolerances of
  // MEMS sensors are a few percent, soft iron of a clean mount a few percent more.
  double max_raw_field_deviation = 0.15;
  // |o| of a magnetometer in multiples of F. The hard iron of a clean board and strap is
  // well under the Earth's field; several F comes from a magnet or magnetised steel next to
  // the sensor, which also eats the sensor's range and moves with temperature.
  double max_mag_offset_in_field = 4.0;
  // |o| of an accelerometer in units of g: MEMS zero-g offsets are below 0.15 g (datasheet
  // limits); half a g is a wrong unit or range setting, or a sensor that is damaged.
  double max_accel_offset_in_g = 0.5;
  // The condition number of the solve: beyond 1e4 the noise of one pose can move the
  // parameters by up to 1e4 times its relative size, so the calibration rests on the luck of
  // the poses. The 12-pose icosahedron gives 2 to 5 for the I-Calibrations and ellipsoid9,
  // 50 to 1e3 for Algorithm 1 (raw coordinates, a hard-iron offset near the field).
  double max_condition_number = 1e4;
};

// The failures of a result (empty: accepted). A refused result (not ok, fallback or
// not_converged) yields one failure, its message.
std::vector<std::string> check_acceptance(const CalibrationResult& result, const Reference& ref,
                                          const AcceptanceBounds& bounds = {});

// The factor converting a raw unit to the calibrated unit of the sensor (uT for the
// magnetometer, m/s^2 for the accelerometer); nullopt when the unit is not a physical one
// ("counts", "raw", "LSB", "").
std::optional<double> to_calibrated_unit_factor(std::string_view raw_units, Sensor sensor);

}  // namespace physiod::calibration
