// AK09916 (the magnetometer die inside the ICM-20948) register map: address, registers,
// bits, modes, scale and timings (AKM AK09916C datasheet: 9 "Registers" map and
// descriptions, 6 "Operation modes", table 5 magnetic characteristics). Cross-checked
// against PX4's AKM_AK09916_registers.hpp. It is reached through the ICM-20948's
// auxiliary I2C master (slave 0 reads, slave 4 single-byte writes) or directly in
// bypass mode.
#pragma once

#include <cstdint>
#include <type_traits>

namespace physiod::drivers::imu::ak09916 {

inline constexpr std::uint8_t kI2cAddress = 0x0C;  // fixed, 0b0001100

enum class Register : std::uint8_t {
  WIA1 = 0x00,   // company id
  WIA2 = 0x01,   // device id
  RSV1 = 0x02,   // reserved (AKM internal)
  RSV2 = 0x03,
  ST1 = 0x10,    // status 1
  HXL = 0x11,    // measurement data, little-endian int16 per axis (HXL, HXH, ..., HZH)
  HXH = 0x12,
  HYL = 0x13,
  HYH = 0x14,
  HZL = 0x15,
  HZH = 0x16,
  TMPS = 0x17,   // dummy (reads 0); ST1..ST2 read in one burst covers it
  ST2 = 0x18,    // status 2: reading it ends the measurement-data read
  CNTL1 = 0x30,  // dummy
  CNTL2 = 0x31,  // mode
  CNTL3 = 0x32,  // soft reset
  TS1 = 0x33,    // test, do not write
  TS2 = 0x34,
};

inline constexpr std::uint8_t kCompanyId = 0x48;  // WIA1
inline constexpr std::uint8_t kDeviceId = 0x09;   // WIA2

// ST1.
enum class St1 : std::uint8_t {
  DOR = 0x02,   // data overrun: a measurement was skipped (data not read before the next)
  DRDY = 0x01,  // data ready (single / continuous / self-test)
};

// ST2.
enum class St2 : std::uint8_t {
  HOFL = 0x08,  // magnetic sensor overflow: |H| sum beyond 4912 uT, the data is invalid
};

// CNTL2 MODE[4:0].
enum class Mode : std::uint8_t {
  POWER_DOWN = 0x00,
  SINGLE = 0x01,
  CONTINUOUS_10HZ = 0x02,   // continuous measurement mode 1
  CONTINUOUS_20HZ = 0x04,   // mode 2
  CONTINUOUS_50HZ = 0x06,   // mode 3
  CONTINUOUS_100HZ = 0x08,  // mode 4
  SELF_TEST = 0x10,
};
inline constexpr std::uint8_t kModeMask = 0x1F;

// CNTL3.
enum class Cntl3 : std::uint8_t {
  SRST = 0x01,  // soft reset; self-clearing
};

// Measurement: 16-bit two's complement, 0.15 uT/LSB, range +-4912 uT (datasheet table 5:
// "measurement data output range -32752..32752" = +-4912 uT).
inline constexpr double kScale_uT_per_lsb = 0.15;
inline constexpr double kRange_uT = 4912.0;
inline constexpr std::int16_t kRawMax = 32752;

// Timings. A single measurement is ready within the datasheet's measurement time (about
// 7-8.5 ms; the wait here takes the upper figure). From power-down to another mode wait
// at least 100 us (datasheet 6 "Operation modes"); the same wait is used after SRST.
inline constexpr std::int64_t kSingleMeasurement_ns = 8'500'000;
inline constexpr std::int64_t kModeTransitionWait_ns = 100'000;
inline constexpr std::int64_t kResetWait_ns = 100'000;

// Period of a continuous mode, 0 when the mode is not continuous.
constexpr std::int64_t continuous_period_ns(Mode m) {
  switch (m) {
    case Mode::CONTINUOUS_10HZ: return 100'000'000;
    case Mode::CONTINUOUS_20HZ: return 50'000'000;
    case Mode::CONTINUOUS_50HZ: return 20'000'000;
    case Mode::CONTINUOUS_100HZ: return 10'000'000;
    default: return 0;
  }
}

// Inside the ICM-20948 the AK09916's axes are not the accelerometer's and gyroscope's:
// x is the same, y and z point the other way (ICM-20948 datasheet, "orientation of axes
// of sensitivity" figures). field_in_icm_frame = (hx, -hy, -hz); the model applies the
// inverse when it measures a field given in the ICM's frame.
inline constexpr int kAxisSignInIcmFrame[3] = {+1, -1, -1};

template <typename E>
  requires std::is_enum_v<E>
constexpr std::uint8_t value(E e) {
  return static_cast<std::uint8_t>(e);
}

}  // namespace physiod::drivers::imu::ak09916
