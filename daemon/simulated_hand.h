// physiod --simulate's IMU for a calibration: the sensor errors the simulated chip reads
// with (--simulate-imu-errors) and a hand that takes the IMU off the simulated athlete's
// ankle and holds it still in a pose (PUT /api/v1/simulation/imu), so that a test can
// tumble it through the guided procedure's 12 poses and check the calibration against the
// errors it injected.
//
// Errors: raw = D v_true + b for each sensor (model/calibration/pose_simulator.h's
// SensorModel; scale and cross-axis terms, and soft iron, in D; offsets and hard iron in
// b), on the motion's body-frame values (m/s^2, uT), before the device model's own
// quantisation and noise. The ideal calibration is then G = D^-1, o = -D^-1 b.
// A held pose (model/calibration/pose_set.h): up is the up direction in the sensor frame,
// the heading that of its reference axis from magnetic north; the sensor is at rest in the
// simulated athlete's field (drivers/imu/motion.h mid_latitude_field_uT: 50 uT, dipping
// 60 deg), with magnetic north along the level frame's y.
#pragma once

#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <variant>

#include "api/backend.h"
#include "drivers/imu/motion.h"
#include "model/calibration/pose_simulator.h"

namespace physiod::daemon {

struct SimulatedSensorErrors {
  calibration::SensorModel accel;  // b in m/s^2
  calibration::SensorModel mag;    // b in uT
};

// {"accel": {"D": [[3], [3], [3]], "b": [3]}, "mag": {...}}: either sensor, either member
// may be left out (identity, zero); D must be invertible. The errors, or why not.
std::variant<SimulatedSensorErrors, std::string> parse_sensor_errors(const std::string& json_text);
// The same from a file.
std::variant<SimulatedSensorErrors, std::string> read_sensor_errors(const std::string& path);

class SimulatedHand {
 public:
  explicit SimulatedHand(SimulatedSensorErrors errors = {});

  // A pose to hold, or none: back on the ankle (thread-safe; the IMU thread sees it at its
  // next sample).
  void hold(const std::optional<api::SimulatedPose>& pose);
  // The motion the device model samples: the ankle's, or the held pose's, with the errors.
  drivers::imu::MotionTrajectory wear(drivers::imu::MotionTrajectory ankle);

 private:
  struct Shared {
    std::mutex mutex;
    std::optional<drivers::imu::MotionState> held;  // at rest in the pose, without the errors
  };
  SimulatedSensorErrors errors_;
  std::shared_ptr<Shared> shared_ = std::make_shared<Shared>();
};

}  // namespace physiod::daemon
