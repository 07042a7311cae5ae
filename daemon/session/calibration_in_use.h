// The IMU calibration a session runs with (issue 14: fixed for the session, applied to
// every sample before the phase detector; identity, with a warning, when none is stored).
// At the start the session takes the active calibration of each sensor
// (db calibrations, the Calibration JSON of api/calibration_json.h) that can be applied to
// the driver's samples: raw units equal to the sample's SI units ("m/s^2" for the
// accelerometer, "uT" for the magnetometer; a calibration made on counts or in g is for
// another input) and not refused by its own acceptance check. What it takes is recorded
// in the session (sessions.calibration_json), so that a replay and a resume apply the
// very same numbers: the JSON prints doubles in their shortest round-trip form.
// The raw sample is what the store keeps; only the stages see the calibrated one.
#pragma once

#include <optional>
#include <string>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

#include "drivers/imu/imu_sample.h"
#include "model/calibration/calibration_types.h"

namespace physiod::daemon::session {

struct CalibrationInUse {
  std::optional<calibration::Calibration> accel, mag;  // none: identity

  // v_cal = G v_raw + o on the accelerometer's and the magnetometer's SI values; the
  // gyroscope, the counts and the time as they are.
  drivers::imu::ImuSample apply(const drivers::imu::ImuSample& raw) const;
};

// One stored calibration offered for a session: its row id and JSON text.
struct OfferedCalibration {
  std::int64_t id = 0;
  std::string json;
};

struct CalibrationChoice {
  CalibrationInUse in_use;
  nlohmann::ordered_json record;      // what sessions.calibration_json stores
  std::vector<std::string> warnings;  // one sentence each: a sensor left uncalibrated, and why
};

// Whether the driver's samples can take a stored calibration (its JSON): the calibration,
// or why not, as words that follow "calibration N" ("was made on counts, the samples are in
// m/s^2", "failed its acceptance check", "cannot be read (...)").
std::variant<calibration::Calibration, std::string> applicable_calibration(const std::string& json);

// From the active calibration of each sensor (none when there is none).
CalibrationChoice choose_calibration(const std::optional<OfferedCalibration>& accel,
                                     const std::optional<OfferedCalibration>& mag);

// Back from a session's record (a replay, a resume); identity for a sensor it does not hold.
CalibrationInUse calibration_from_record(const std::string& calibration_json);

}  // namespace physiod::daemon::session
