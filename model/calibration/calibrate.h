// The calibration entry points the `physio calibrate` command and the guided procedure use
// (METHOD.md section 1): validate the observations, run the method (or choose one), fall
// back where a method is ill-conditioned, and fill the quality and its acceptance.
//
// Accelerometer: magnitude6 ("accel6"), magnitude9 ("accel9", the default) or ellipsoid9,
// against ref.g_mps2 (magnitude_calibration.h, ellipsoid_fit.h).
// Magnetometer: magnitude6/magnitude9 ("mcal6"/"mcal9") or ellipsoid9 against ref.field_uT;
// ical6, ical9, ical12 or combined with the calibrated accelerometer
// (inclination_calibration.h); nullopt = auto:
//  - auto: combined when the I-Calibration (ical12 from 13 observations, else ical9) is
//    well-conditioned, else ellipsoid9 with Status::fallback and the reason in the message;
//  - an I-Calibration (ical*, combined, auto) near the magnetic equator (|sin I| < 0.2)
//    falls back to ellipsoid9 (Status::fallback, the message names the inclination); an
//    explicit ical* that is ill-conditioned for another reason (poses too alike) is
//    refused with Status::ill_conditioned.
// Refusals: fewer observations than the method's minimum (minimum_observations:
// "6 poses given, ical12 needs at least 13") -> too_few_observations; a NaN or infinite
// value -> invalid_input naming the observation; a zero, negative or non-finite reference ->
// invalid_input.
// The quality (quality.h) is filled for ok, fallback and not_converged results: magnitude
// figures, the inclination error of a magnetometer calibration (with the calibrated
// accelerometer's up direction), the heading error when the true calibrated field is given,
// the condition number, and the acceptance (acceptance.h).
#pragma once

#include <Eigen/Dense>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "model/calibration/acceptance.h"
#include "model/calibration/calibration_types.h"
#include "model/calibration/ellipsoid_fit.h"
#include "model/calibration/inclination_calibration.h"
#include "model/calibration/magnitude_calibration.h"

namespace physiod::calibration {

struct CalibrateOptions {
  // The raw units as the input states them ("counts", "uT", "g", ...): stored in the
  // calibration, and a physical unit enables the raw field-strength check of the acceptance.
  std::string raw_units;
  AcceptanceBounds acceptance;
  MagnitudeOptions magnitude;
  EllipsoidOptions ellipsoid;
  InclinationOptions inclination;
};

CalibrationResult calibrate_accelerometer(std::span<const Observation> obs, const Reference& ref,
                                          Method m = Method::magnitude9, const CalibrateOptions& options = {});

// auto, as the magnetometer's: accel9 (scale, cross-axis terms and offset) when the poses
// determine it; else accel6 (scale and offset per axis) with status fallback and the
// reason: fewer than the 10 poses accel9 needs, or accel9 ill-conditioned or not
// converged. The request is accel9; poses too alike or bad input are refused as accel9's.
CalibrationResult calibrate_accelerometer_auto(std::span<const Observation> obs, const Reference& ref,
                                               const CalibrateOptions& options = {});

// accel: the accelerometer calibration giving the up direction of each observation (its
// sensor field is not checked: an identity calibration uses the raw directions, which the
// magnitude methods need only for the inclination figure). true_mag_calibrated: the true
// field in the accelerometer frame, one per observation (simulations), for heading_rms_deg.
CalibrationResult calibrate_magnetometer(std::span<const Observation> obs, const Calibration& accel, const Reference& ref,
                                         std::optional<Method> m,
                                         const std::vector<Eigen::Vector3d>* true_mag_calibrated = nullptr,
                                         const CalibrateOptions& options = {});

}  // namespace physiod::calibration
