// physiod --simulate's IMU for a calibration (see simulated_hand.h).
#include "daemon/simulated_hand.h"

#include <cmath>
#include <fstream>
#include <sstream>
#include <nlohmann/json.hpp>

#include "model/calibration/pose_set.h"
#include "model/common/units.h"

namespace physiod::daemon {
namespace {

std::optional<std::string> read_model(const nlohmann::json& j, const char* name, calibration::SensorModel& out) {
  if (!j.contains(name)) return std::nullopt;
  const nlohmann::json& m = j[name];
  const std::string where = std::string(name);
  if (!m.is_object()) return where + " must be an object with D (3x3) and b (3)";
  for (const auto& [key, value] : m.items())
    if (key != "D" && key != "b") return where + ": unknown member '" + key + "'";
  if (m.contains("D")) {
    const nlohmann::json& d = m["D"];
    if (!d.is_array() || d.size() != 3) return where + ".D must be 3 rows of 3 numbers";
    for (std::size_t r = 0; r < 3; ++r) {
      if (!d[r].is_array() || d[r].size() != 3) return where + ".D must be 3 rows of 3 numbers";
      for (std::size_t c = 0; c < 3; ++c) {
        if (!d[r][c].is_number()) return where + ".D must be 3 rows of 3 numbers";
        out.d(static_cast<int>(r), static_cast<int>(c)) = d[r][c].get<double>();
      }
    }
    // A sensor whose D is near singular reads (almost) nothing along some direction.
    constexpr double kMinDeterminant = 1e-3;
    if (!out.d.allFinite() || !(std::abs(out.d.determinant()) > kMinDeterminant)) return where + ".D is not invertible";
  }
  if (m.contains("b")) {
    const nlohmann::json& b = m["b"];
    if (!b.is_array() || b.size() != 3) return where + ".b must be 3 numbers";
    for (std::size_t k = 0; k < 3; ++k) {
      if (!b[k].is_number()) return where + ".b must be 3 numbers";
      out.b(static_cast<int>(k)) = b[k].get<double>();
    }
    if (!out.b.allFinite()) return where + ".b must be finite";
  }
  return std::nullopt;
}

Eigen::Vector3d with_error(const calibration::SensorModel& m, const Eigen::Vector3d& v) { return m.d * v + m.b; }

}  // namespace

std::variant<SimulatedSensorErrors, std::string> parse_sensor_errors(const std::string& json_text) {
  const nlohmann::json j = nlohmann::json::parse(json_text, nullptr, false);
  if (!j.is_object()) return std::string("not a JSON object");
  for (const auto& [key, value] : j.items())
    if (key != "accel" && key != "mag") return "unknown member '" + key + "' (accel, mag)";
  SimulatedSensorErrors e;
  if (auto error = read_model(j, "accel", e.accel)) return *error;
  if (auto error = read_model(j, "mag", e.mag)) return *error;
  return e;
}

std::variant<SimulatedSensorErrors, std::string> read_sensor_errors(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  if (!in) return std::string("cannot be read");
  return parse_sensor_errors(text.str());
}

SimulatedHand::SimulatedHand(SimulatedSensorErrors errors) : errors_(std::move(errors)) {}

void SimulatedHand::hold(const std::optional<api::SimulatedPose>& pose) {
  std::optional<drivers::imu::MotionState> held;
  if (pose) {
    // The ankle's world field, as magnitude and dip: F (0, cos I, -sin I) with north on y.
    const Eigen::Vector3d ankle_field = drivers::imu::mid_latitude_field_uT();
    const double f_uT = ankle_field.norm();
    const double dip_rad = std::atan2(-ankle_field.z(), std::hypot(ankle_field.x(), ankle_field.y()));
    const Eigen::Matrix3d sensor_to_level = calibration::sensor_to_level(pose->up, pose->heading_deg * kRadPerDeg);
    drivers::imu::MotionState s;
    s.specific_force_mps2 = kStandardGravity_mps2 * pose->up.normalized();
    s.field_uT = f_uT * calibration::field_direction_in_sensor(sensor_to_level, dip_rad);
    held = s;
  }
  std::lock_guard lock(shared_->mutex);
  shared_->held = held;
}

drivers::imu::MotionTrajectory SimulatedHand::wear(drivers::imu::MotionTrajectory ankle) {
  return [ankle = std::move(ankle), errors = errors_, shared = shared_](double t_s) {
    std::optional<drivers::imu::MotionState> held;
    {
      std::lock_guard lock(shared->mutex);
      held = shared->held;
    }
    drivers::imu::MotionState s = held ? *held : ankle(t_s);
    s.specific_force_mps2 = with_error(errors.accel, s.specific_force_mps2);
    s.field_uT = with_error(errors.mag, s.field_uT);
    return s;
  };
}

}  // namespace physiod::daemon
