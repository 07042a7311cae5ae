// One 9-axis IMU sample as the drivers deliver it (drivers/imu/icm20948/icm20948.h) and
// the calibration and phase stages take it: SI units in the accelerometer/gyroscope's
// sensor frame (ICM-20948 datasheet DS-000189 rev 1.3, "orientation of axes of
// sensitivity"; the magnetometer is mapped onto those axes by the driver).
#pragma once

#include <cstdint>

#include <Eigen/Core>

namespace physiod::drivers::imu {

struct ImuSample {
  std::int64_t t_ns = 0;      // when the chip took it: the data-ready edge time, CLOCK_MONOTONIC
  std::uint64_t sequence = 0;  // the chip's sample index since streaming began; a gap is samples lost
  Eigen::Vector3d accel_mps2 = Eigen::Vector3d::Zero();  // specific force, m/s^2 (at rest z up: +9.81 on z)
  Eigen::Vector3d gyro_rps = Eigen::Vector3d::Zero();    // angular rate, rad/s
  Eigen::Vector3d mag_uT = Eigen::Vector3d::Zero();      // the latest magnetometer measurement, uT
  double temp_c = 0.0;        // die temperature, degC
  bool mag_fresh = false;     // mag_uT is a new measurement (AK09916 ST1.DRDY), not a repeat
  bool mag_overflow = false;  // the magnetometer saturated (ST2.HOFL): mag_uT is not valid
};

}  // namespace physiod::drivers::imu
