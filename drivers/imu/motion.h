// What an IMU feels, as a function of time: the motion the ICM-20948 device model
// (icm20948/icm20948_model.h) samples. Everything is in the body frame, which is the
// accelerometer/gyroscope's sensor frame (ICM-20948 datasheet, "orientation of axes of
// sensitivity"): the model maps the field onto the AK09916's own axes itself.
// Ready-made trajectories: at rest (gravity on +z, a 50 uT field), a slow tumble about a
// fixed body axis, and a recording played back in a loop (a simulated stair session).
#pragma once

#include <cmath>
#include <functional>
#include <memory>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "model/common/units.h"

namespace physiod::drivers::imu {

struct MotionState {
  // What an accelerometer measures: a_body - g_body; at rest, flat, z up: (0, 0, +9.80665).
  Eigen::Vector3d specific_force_mps2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_rate_rps = Eigen::Vector3d::Zero();  // body rate, rad/s
  Eigen::Vector3d field_uT = Eigen::Vector3d::Zero();         // magnetic flux density, uT
  double temp_c = 25.0;                                        // die temperature, degC
};

// t_s: seconds since the model was made (its time 0).
using MotionTrajectory = std::function<MotionState(double t_s)>;

// A 50 uT field inclined 60 degrees below the horizon along +x (a mid-latitude northern
// field with the sensor's x to the north and z up): (25, 0, -43.30) uT.
inline Eigen::Vector3d mid_latitude_field_uT() { return {25.0, 0.0, -25.0 * 1.7320508075688772}; }

// At rest, flat, z up.
inline MotionTrajectory still_motion(const Eigen::Vector3d& field_uT = mid_latitude_field_uT(), double temp_c = 25.0) {
  return [field_uT, temp_c](double) {
    MotionState s;
    s.specific_force_mps2 = Eigen::Vector3d(0.0, 0.0, kStandardGravity_mps2);
    s.field_uT = field_uT;
    s.temp_c = temp_c;
    return s;
  };
}

// A rigid tumble at a constant body rate about a fixed unit axis, starting flat and z
// up at t = 0: the attitude is R(t) = exp(rate * t * [axis]x) (body to world), so the
// world's up-gravity reaction and field appear in the body as R(t)^T times them.
inline MotionTrajectory slow_tumble(double rate_rps = 0.5,
                                    const Eigen::Vector3d& axis = Eigen::Vector3d(1.0, 1.0, 1.0).normalized(),
                                    const Eigen::Vector3d& field_world_uT = mid_latitude_field_uT(),
                                    double temp_c = 25.0) {
  const Eigen::Vector3d unit_axis = axis.normalized();
  return [rate_rps, unit_axis, field_world_uT, temp_c](double t_s) {
    const Eigen::Matrix3d body_to_world = Eigen::AngleAxisd(rate_rps * t_s, unit_axis).toRotationMatrix();
    MotionState s;
    s.specific_force_mps2 = body_to_world.transpose() * Eigen::Vector3d(0.0, 0.0, kStandardGravity_mps2);
    s.angular_rate_rps = rate_rps * unit_axis;
    s.field_uT = body_to_world.transpose() * field_world_uT;
    s.temp_c = temp_c;
    return s;
  };
}

// A recording of `states` at rate_hz (state k at t = k / rate_hz) played back, each held
// until the next (a sample-and-hold: the chip's own sample grid need not match), and
// repeated from the start every states.size() / rate_hz seconds. Empty states: at rest.
inline MotionTrajectory looped_motion(std::vector<MotionState> states, double rate_hz) {
  if (states.empty() || !(rate_hz > 0.0)) return still_motion();
  auto recording = std::make_shared<const std::vector<MotionState>>(std::move(states));
  return [recording, rate_hz](double t_s) {
    const double n = static_cast<double>(recording->size());
    double k = std::floor(std::fmod(t_s * rate_hz, n));
    if (k < 0.0) k += n;
    return (*recording)[static_cast<std::size_t>(k) % recording->size()];
  };
}

}  // namespace physiod::drivers::imu
