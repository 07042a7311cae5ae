// Simulated static calibration observations from a known sensor model (for the tests, the
// benches and the seed's 2000-run study, seed section 3.3.2): pure and deterministic given
// a seed (model/common/rng.h).
//
// Frames and conventions:
//  - the local level frame is east-north-up, up = (0, 0, 1); the field there is
//    F (0, cos I, -sin I) (magnetic north along y, dipping below the horizontal for I > 0),
//    the accelerometer's specific force at rest is g (0, 0, 1) (calibration_types.h);
//  - a pose is the rotation R mapping sensor (accelerometer) coordinates to level
//    coordinates, v_level = R v_sensor: its columns are the sensor axes in east-north-up;
//  - the magnetometer's axes may be rotated relative to the accelerometer's by mag_frame:
//    v_mag_axes = mag_frame v_accel_axes (the seed's tolerance rotation R_x R_y R_z, eq.
//    3.31 to 3.34);
//  - each sensor reads raw = D (v_true + n) + b, with v_true in its own axes in physical
//    units (m/s^2, uT) and n Gaussian noise of SD noise_fraction * g (or F) per axis, so the
//    ideal calibration (v_cal = G raw + o, in the accelerometer frame) is G = D^-1,
//    o = -D^-1 b for the accelerometer and G = mag_frame^T D^-1, o = -G b for the
//    magnetometer.
#pragma once

#include <Eigen/Dense>
#include <cstdint>
#include <numbers>
#include <span>
#include <vector>

#include "model/calibration/calibration_types.h"
#include "model/common/rng.h"
#include "model/common/units.h"

namespace physiod::calibration {

// raw = D v_true + b.
struct SensorModel {
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
};

struct SimulationSetup {
  Reference reference{kStandardGravity_mps2, 50.0, 60.0 * kRadPerDeg};
  SensorModel accel;
  SensorModel mag;
  Eigen::Matrix3d mag_frame = Eigen::Matrix3d::Identity();
  double accel_noise_fraction = 0.0;  // noise SD per axis / g
  double mag_noise_fraction = 0.0;    // noise SD per axis / F
  Eigen::Vector3d gyro_bias_rps = Eigen::Vector3d::Zero();
  double gyro_noise_rps = 0.0;        // SD per axis of a pose's mean rate
  std::uint32_t seed = 1;
};

struct SimulatedPoses {
  std::vector<Observation> observations;
  std::vector<Eigen::Vector3d> true_accel_mps2;  // specific force, accelerometer frame, noise-free
  std::vector<Eigen::Vector3d> true_mag_uT;      // field in the accelerometer frame, noise-free
};

SimulatedPoses simulate_poses(const SimulationSetup& setup, std::span<const Eigen::Matrix3d> poses);

Calibration ideal_accel_calibration(const SimulationSetup& setup);
Calibration ideal_mag_calibration(const SimulationSetup& setup);

// F (0, cos I, -sin I) in east-north-up.
Eigen::Vector3d level_field_uT(const Reference& ref);

// The pose whose up direction, in sensor coordinates, is up_sensor (any length > 0), turned
// by heading_rad about the level up axis: R = R_up(heading) R0 with R0 the shortest
// rotation taking up_sensor to (0, 0, 1).
Eigen::Matrix3d pose_from_up(const Eigen::Vector3d& up_sensor, double heading_rad);

// The 12 icosahedron directions (pose_set.h: icosahedron_directions) as poses, the i-th
// turned to the heading i * heading_step_rad (30 deg:
// spread headings for tests; the guided procedure's optimised headings are in pose_set.h).
std::vector<Eigen::Matrix3d> icosahedron_poses(double heading_step_rad = std::numbers::pi / 6.0);

// A rotation uniform on SO(3) (Shoemake 1992, "Uniform random rotations", Graphics Gems III:
// a uniform unit quaternion from three uniforms).
Eigen::Matrix3d random_rotation(Rng& rng);
// R_x(phi_x) R_y(phi_y) R_z(phi_z), the seed's eq. 3.31 to 3.34 (angles in radians).
Eigen::Matrix3d rotation_xyz(double phi_x_rad, double phi_y_rad, double phi_z_rad);

// The seed's random sensor errors (section 3.4.1): D = I + E with every entry of E (scale
// errors on the diagonal, misalignments off it) drawn from U(-scale_misalignment,
// +scale_misalignment), and b_j from U(-offset_max, +offset_max) (raw units).
SensorModel random_sensor_model(Rng& rng, double scale_misalignment, double offset_max);

}  // namespace physiod::calibration
