// One 9-axis IMU sample as the drivers deliver it (drivers/imu/icm20948/icm20948.h) and
// the calibration and phase stages take it: SI units in the accelerometer/gyroscope's
// sensor frame (ICM-20948 datasheet DS-000189 rev 1.3, "orientation of axes of
// sensitivity"; the magnetometer is mapped onto those axes by the driver), beside the raw
// counts and the scale they were converted with. The SI members are computed from the
// counts by to_si() and nothing else, so a store that keeps counts + scale (db/imu_chunk.h)
// recomputes them bit-identically on replay.
#pragma once

#include <array>
#include <cstdint>

#include <Eigen/Core>

namespace physiod::drivers::imu {

// The raw two's-complement counts of one sample, as the chip's data registers gave them,
// on the sample's axes: the accelerometer's and gyroscope's own; the magnetometer's counts
// turned onto those axes by the driver (a sign per axis, exact for every count the
// magnetometer can output).
struct ImuCounts {
  std::array<std::int16_t, 3> accel = {0, 0, 0};
  std::array<std::int16_t, 3> gyro = {0, 0, 0};
  std::array<std::int16_t, 3> mag = {0, 0, 0};
  std::int16_t temp = 0;

  friend bool operator==(const ImuCounts&, const ImuCounts&) = default;
};

// What turns counts into SI units: one factor per sensor, linear through zero, and the
// temperature's offset (temp_c = temp_offset_c + temp_c_per_count * count). The
// full-scale codes are the chip's selection fields the factors follow from (for the
// ICM-20948 ACCEL_FS_SEL 0..3 = +-2/4/8/16 g, GYRO_FS_SEL 0..3 = +-250/500/1000/2000 dps),
// kept so a stored sample says which range saturated.
struct ImuScale {
  std::uint8_t accel_fs_code = 0;
  std::uint8_t gyro_fs_code = 0;
  double accel_mps2_per_count = 0.0;
  double gyro_rps_per_count = 0.0;
  double mag_uT_per_count = 0.0;
  double temp_c_per_count = 0.0;
  double temp_offset_c = 0.0;

  friend bool operator==(const ImuScale&, const ImuScale&) = default;
};

// The SI values of a sample's counts.
struct ImuSi {
  Eigen::Vector3d accel_mps2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro_rps = Eigen::Vector3d::Zero();
  Eigen::Vector3d mag_uT = Eigen::Vector3d::Zero();
  double temp_c = 0.0;
};

// counts * factor per axis, and the temperature's offset + factor * count. Out of line
// (imu_sample.cpp) on purpose: every caller runs the same compiled arithmetic, so the
// compiler cannot contract it differently (an FMA) in one caller than in another.
ImuSi to_si(const ImuCounts& counts, const ImuScale& scale);

struct ImuSample {
  std::int64_t t_ns = 0;      // when the chip took it: the data-ready edge time, CLOCK_MONOTONIC
  std::uint64_t sequence = 0;  // the chip's sample index since streaming began; a gap is samples lost
  Eigen::Vector3d accel_mps2 = Eigen::Vector3d::Zero();  // specific force, m/s^2 (at rest z up: +9.81 on z)
  Eigen::Vector3d gyro_rps = Eigen::Vector3d::Zero();    // angular rate, rad/s
  Eigen::Vector3d mag_uT = Eigen::Vector3d::Zero();      // the latest magnetometer measurement, uT
  double temp_c = 0.0;        // die temperature, degC
  bool mag_fresh = false;     // mag_uT is a new measurement (AK09916 ST1.DRDY), not a repeat
  bool mag_overflow = false;  // the magnetometer saturated (ST2.HOFL): mag_uT is not valid
  ImuCounts counts;           // what the SI members above were computed from
  ImuScale scale;             // ... with this scale
};

// Sets s's SI members to to_si(s.counts, s.scale): the one way a sample gets them.
void set_si_from_counts(ImuSample& s);

}  // namespace physiod::drivers::imu
