// Simulated static calibration observations (see the header for frames and conventions).
#include "model/calibration/pose_simulator.h"

#include <cmath>

#include "model/calibration/pose_set.h"

namespace physiod::calibration {

Eigen::Vector3d level_field_uT(const Reference& ref) {
  return ref.field_uT * Eigen::Vector3d(0.0, std::cos(ref.inclination_rad), -std::sin(ref.inclination_rad));
}

SimulatedPoses simulate_poses(const SimulationSetup& setup, std::span<const Eigen::Matrix3d> poses) {
  Rng rng(setup.seed);
  const auto noise = [&rng](double sd) { return Eigen::Vector3d(sd * rng.normal(), sd * rng.normal(), sd * rng.normal()); };
  const Eigen::Vector3d gravity_level(0.0, 0.0, setup.reference.g_mps2);
  const Eigen::Vector3d field_level = level_field_uT(setup.reference);
  SimulatedPoses out;
  out.observations.reserve(poses.size());
  for (const Eigen::Matrix3d& r : poses) {
    const Eigen::Vector3d a = r.transpose() * gravity_level;
    const Eigen::Vector3d m = r.transpose() * field_level;
    Observation o;
    o.accel = setup.accel.d * (a + noise(setup.accel_noise_fraction * setup.reference.g_mps2)) + setup.accel.b;
    o.mag = setup.mag.d * (setup.mag_frame * m + noise(setup.mag_noise_fraction * setup.reference.field_uT)) + setup.mag.b;
    o.gyro = setup.gyro_bias_rps + noise(setup.gyro_noise_rps);
    out.observations.push_back(o);
    out.true_accel_mps2.push_back(a);
    out.true_mag_uT.push_back(m);
  }
  return out;
}

Calibration ideal_accel_calibration(const SimulationSetup& setup) {
  Calibration c;
  c.sensor = Sensor::accel;
  c.G = setup.accel.d.inverse();
  c.o = -c.G * setup.accel.b;
  return c;
}

Calibration ideal_mag_calibration(const SimulationSetup& setup) {
  Calibration c;
  c.sensor = Sensor::mag;
  c.G = setup.mag_frame.transpose() * setup.mag.d.inverse();
  c.o = -c.G * setup.mag.b;
  return c;
}

Eigen::Matrix3d pose_from_up(const Eigen::Vector3d& up_sensor, double heading_rad) {
  const Eigen::Matrix3d r0 = Eigen::Quaterniond::FromTwoVectors(up_sensor.normalized(), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return Eigen::AngleAxisd(heading_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix() * r0;
}

std::vector<Eigen::Matrix3d> icosahedron_poses(double heading_step_rad) {
  const std::vector<Eigen::Vector3d> ups = icosahedron_directions();
  std::vector<Eigen::Matrix3d> poses;
  poses.reserve(ups.size());
  for (std::size_t i = 0; i < ups.size(); ++i) poses.push_back(pose_from_up(ups[i], static_cast<double>(i) * heading_step_rad));
  return poses;
}

Eigen::Matrix3d random_rotation(Rng& rng) {
  const double u1 = rng.uniform(), u2 = rng.uniform(), u3 = rng.uniform();
  const double a = std::sqrt(1.0 - u1), b = std::sqrt(u1);
  const double t2 = 2.0 * std::numbers::pi * u2, t3 = 2.0 * std::numbers::pi * u3;
  const Eigen::Quaterniond q(b * std::cos(t3), a * std::sin(t2), a * std::cos(t2), b * std::sin(t3));
  return q.normalized().toRotationMatrix();
}

Eigen::Matrix3d rotation_xyz(double phi_x_rad, double phi_y_rad, double phi_z_rad) {
  return (Eigen::AngleAxisd(phi_x_rad, Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(phi_y_rad, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(phi_z_rad, Eigen::Vector3d::UnitZ()))
      .toRotationMatrix();
}

SensorModel random_sensor_model(Rng& rng, double scale_misalignment, double offset_max) {
  SensorModel m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m.d(r, c) += rng.uniform(-scale_misalignment, scale_misalignment);
  for (int j = 0; j < 3; ++j) m.b(j) = rng.uniform(-offset_max, offset_max);
  return m;
}

}  // namespace physiod::calibration
