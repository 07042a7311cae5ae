// ICM-20948 data frames: the record the direct burst and each FIFO frame share, parsed
// into raw counts (ImuCounts) and the AK09916 status bits, and the sample made from them
// with the scale of the configured full scales (drivers/imu/imu_sample.h: SI by to_si).
// The frame is in register order from ACCEL_XOUT_H (bank 0 0x2D..0x43; the FIFO writes its
// sources in register order: datasheet FIFO_EN_1/2): accel x/y/z, gyro x/y/z, TEMP_OUT,
// all big-endian, then what slave 0 read from the AK09916, ST1 through ST2, little-endian
// HX/HY/HZ (AK09916 section 9). Pure: no bus.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "drivers/imu/icm20948/ak09916_registers.h"
#include "drivers/imu/icm20948/icm20948_registers.h"
#include "drivers/imu/imu_sample.h"

namespace physiod::drivers::imu {

// Accelerometer, gyroscope, temperature: ACCEL_XOUT_H up to EXT_SLV_SENS_DATA_00 (14 bytes).
inline constexpr std::size_t kFrameSensorBytes =
    icm20948::value(icm20948::Bank0::EXT_SLV_SENS_DATA_00) - icm20948::value(icm20948::Bank0::ACCEL_XOUT_H);
// Slave 0 reads the AK09916 from ST1 through ST2 (9 bytes): reading ST2 ends the
// AK09916's data protection, so a measurement that completed meanwhile is released.
inline constexpr std::size_t kFrameMagBytes =
    ak09916::value(ak09916::Register::ST2) - ak09916::value(ak09916::Register::ST1) + 1;
static_assert(kFrameSensorBytes + kFrameMagBytes == 23, "ACCEL_XOUT_H..EXT_SLV_SENS_DATA_08 is 0x2D..0x43");
static_assert(kFrameMagBytes <= icm20948::value(icm20948::I2cSlvCtrl::I2C_SLV_LENG_MASK),
              "slave 0 reads at most 15 bytes");

struct Icm20948Frame {
  ImuCounts counts;           // the magnetometer's turned onto the ICM's axes; zero without it
  bool mag_fresh = false;     // ST1.DRDY
  bool mag_overrun = false;   // ST1.DOR: a measurement was skipped
  bool mag_overflow = false;  // ST2.HOFL
};

// A frame of kFrameSensorBytes (no magnetometer) or kFrameSensorBytes + kFrameMagBytes.
Icm20948Frame parse_frame(std::span<const std::uint8_t> frame);

// The scale of every sample at these full scales.
ImuScale sample_scale(icm20948::AccelFs accel_fs, icm20948::GyroFs gyro_fs);

// The sample of a parsed frame: counts, flags, scale, SI by set_si_from_counts.
ImuSample make_sample(const Icm20948Frame& frame, std::int64_t t_ns, std::uint64_t sequence, const ImuScale& scale);

}  // namespace physiod::drivers::imu
