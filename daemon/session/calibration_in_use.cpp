// The session's IMU calibration (see calibration_in_use.h).
#include "daemon/session/calibration_in_use.h"

#include "api/calibration_json.h"
#include "api/json_text.h"

namespace physiod::daemon::session {
namespace {

using calibration::Sensor;

// The units of the driver's samples (drivers/imu/imu_sample.h), as a calibration names them.
std::string_view sample_units(Sensor s) { return s == Sensor::accel ? "m/s^2" : "uT"; }
std::string_view sensor_words(Sensor s) { return s == Sensor::accel ? "accelerometer" : "magnetometer"; }

// The calibration of one sensor the session can apply, or why not.
std::optional<calibration::Calibration> take(Sensor sensor, const std::optional<OfferedCalibration>& offered,
                                             nlohmann::ordered_json& record, std::vector<std::string>& warnings) {
  const std::string key(calibration::to_string(sensor));
  record[key] = nullptr;
  const std::string identity = "the " + std::string(sensor_words(sensor)) + "'s raw values are used (identity)";
  if (!offered) {
    warnings.push_back("no " + std::string(sensor_words(sensor)) + " calibration is active: " + identity);
    return std::nullopt;
  }
  const std::string which = std::string(sensor_words(sensor)) + " calibration " + std::to_string(offered->id);
  auto applicable = applicable_calibration(offered->json);
  if (const std::string* why = std::get_if<std::string>(&applicable)) {
    warnings.push_back(which + " " + *why + ": " + identity);
    return std::nullopt;
  }
  if (std::get<calibration::Calibration>(applicable).sensor != sensor) {
    warnings.push_back(which + " is for another sensor: " + identity);
    return std::nullopt;
  }
  nlohmann::ordered_json r = nlohmann::ordered_json::parse(offered->json);
  record[key] = {{"id", offered->id}, {"calibration", std::move(r)}};
  return std::get<calibration::Calibration>(applicable);
}

}  // namespace

std::variant<calibration::Calibration, std::string> applicable_calibration(const std::string& json) {
  const api::CalibrationJson parsed = api::parse_calibration_json(json);
  if (!parsed.ok) return "cannot be read (" + parsed.message + ")";
  const Sensor sensor = parsed.calibration.sensor;
  if (parsed.calibration.raw_units != sample_units(sensor))
    return "was made on " + parsed.calibration.raw_units + ", the samples are in " + std::string(sample_units(sensor));
  const nlohmann::json j = nlohmann::json::parse(json, nullptr, false);
  if (j.contains("quality") && j["quality"].is_object() && j["quality"].value("accepted", true) == false)
    return "failed its acceptance check";
  return parsed.calibration;
}

drivers::imu::ImuSample CalibrationInUse::apply(const drivers::imu::ImuSample& raw) const {
  drivers::imu::ImuSample s = raw;
  if (accel) s.accel_mps2 = accel->apply(raw.accel_mps2);
  if (mag) s.mag_uT = mag->apply(raw.mag_uT);
  return s;
}

CalibrationChoice choose_calibration(const std::optional<OfferedCalibration>& accel,
                                     const std::optional<OfferedCalibration>& mag) {
  CalibrationChoice c;
  c.record = nlohmann::ordered_json::object();
  c.in_use.accel = take(Sensor::accel, accel, c.record, c.warnings);
  c.in_use.mag = take(Sensor::mag, mag, c.record, c.warnings);
  c.record["warnings"] = c.warnings;
  return c;
}

CalibrationInUse calibration_from_record(const std::string& calibration_json) {
  CalibrationInUse in_use;
  const nlohmann::json j = nlohmann::json::parse(calibration_json, nullptr, false);
  if (!j.is_object()) return in_use;
  for (const Sensor sensor : {Sensor::accel, Sensor::mag}) {
    const std::string key(calibration::to_string(sensor));
    if (!j.contains(key) || !j[key].is_object() || !j[key].contains("calibration")) continue;
    const api::CalibrationJson parsed = api::parse_calibration_json(api::json_text(j[key]["calibration"]));
    if (!parsed.ok) continue;
    (sensor == Sensor::accel ? in_use.accel : in_use.mag) = parsed.calibration;
  }
  return in_use;
}

}  // namespace physiod::daemon::session
