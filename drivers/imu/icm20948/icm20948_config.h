// The ICM-20948's configuration as data: what a caller asks for (Icm20948Config), what
// follows from it (the rates, the read mode, the magnetometer's mode), and the
// configuration program the driver's state machine (icm20948.h) runs: the register
// settings it writes, reads back and re-checks while streaming, with the actions and
// waits between them. Register facts: icm20948_registers.h (ICM-20948 datasheet
// DS-000189 rev 1.3) and ak09916_registers.h (AK09916 datasheet section 9). Pure: no bus.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "drivers/imu/icm20948/ak09916_registers.h"
#include "drivers/imu/icm20948/icm20948_registers.h"

namespace physiod::drivers::imu {

// The ICM-20948's 7-bit addresses, b110100X with X the AD0 pin (datasheet, "I2C interface").
inline constexpr std::uint8_t kIcm20948AddressAd0Low = 0x68;
inline constexpr std::uint8_t kIcm20948AddressAd0High = 0x69;

enum class Icm20948ReadMode {
  automatic,  // FIFO above fifo_above_hz or when edges are not samples, direct otherwise
  direct,     // one burst per data-ready edge (needs edges_are_samples)
  fifo,       // the FIFO at any rate
};

struct Icm20948Config {
  std::uint8_t address = kIcm20948AddressAd0Low;
  // Requested gyro/accel output data rate; the chip runs at 1125 / (1 + div) Hz with the
  // divider that comes nearest (100 -> 102.3 Hz, 1125 -> 1125 Hz): see odr_hz().
  double rate_hz = 100.0;
  // Full scales. The defaults leave headroom for an ankle: heel strikes reach ~10 g and
  // the shank swings at up to ~1000 dps when running; resolution is still 4.8 mm/s^2
  // and 1.06 mrad/s per LSB.
  icm20948::AccelFs accel_fs = icm20948::AccelFs::FS_16G;
  icm20948::GyroFs gyro_fs = icm20948::GyroFs::FS_2000_DPS;
  // DLPFCFG (0..7) for GYRO_CONFIG_1 / ACCEL_CONFIG; unset: the widest 3 dB bandwidth at
  // most ODR / 4 (datasheet GYRO_CONFIG_1 and ACCEL_CONFIG tables), see dlpfcfg_for().
  std::optional<std::uint8_t> gyro_dlpfcfg;
  std::optional<std::uint8_t> accel_dlpfcfg;
  bool magnetometer = true;  // read the AK09916 (100 Hz, or the fastest mode not above the ODR)
  Icm20948ReadMode read_mode = Icm20948ReadMode::automatic;
  double fifo_above_hz = 400.0;
  // true: the edges are the INT pin's (one per sample); false: a timer's ticks.
  bool edges_are_samples = true;
  double fifo_read_hz = 100.0;  // FIFO mode: reads per second (frames per read = ODR / this)
  int fifo_size_bytes = icm20948::kFifoSizeDatasheetBytes;  // what the overflow test assumes
  int max_consecutive_errors = 5;  // failed transfers in a row before a reset
  std::int64_t first_backoff_ns = 100'000'000;
  std::int64_t max_backoff_ns = 5'000'000'000;
  // Configuration re-check cadence while streaming: 2 entries per 50 ms cycle through the
  // ~28 entries in 0.7 s, ~1.6 transfers each (bank selects); a spontaneous reset stops
  // the samples, and the stall watch (200 ms) sees that sooner.
  std::int64_t check_interval_ns = 50'000'000;
  // No samples this long (or 20 sample periods, if longer) while streaming: reconfigure.
  std::int64_t stall_ns = 200'000'000;
  int checks_per_call = 2;                     // entries re-read per check
  // true: a refused first probe (no device, wrong WHO_AM_I) is final (State::failed), so a
  // field tool can say so and exit; false: it is retried with backoff like a lost device.
  bool fail_on_first_probe = true;
};

// Empty when the configuration is usable, otherwise why not (one line).
std::string check_config(const Icm20948Config& config);

// The DLPFCFG chosen when the config leaves it unset: the widest 3 dB bandwidth at most
// odr_hz / 4, from the datasheet's tables (gyro: 196.6, 151.8, 119.5, 51.2, 23.9, 11.6,
// 5.7, 361.4 Hz for DLPFCFG 0..7; accel: 246.0, 246.0, 111.4, 50.4, 23.9, 11.5, 5.7, 473 Hz).
std::uint8_t gyro_dlpfcfg_for(double odr_hz);
std::uint8_t accel_dlpfcfg_for(double odr_hz);

// One configuration register: `value` under `mask` is what the driver writes and later
// expects to read back (bits outside the mask are reserved or self-clearing).
struct Icm20948Setting {
  icm20948::Bank bank = icm20948::Bank::USER_BANK_0;
  std::uint8_t reg = 0;
  std::uint8_t value = 0;
  std::uint8_t mask = 0xFF;
  std::string_view name;  // "PWR_MGMT_1"
};

// One step of the configuration program.
struct Icm20948Step {
  enum class Kind {
    setting,     // write settings_[index]
    write,       // a register write that is an action, not a setting (resets, interim values)
    wait,        // let wait_ns pass
    slv4_write,  // AK09916 register `reg` = value, through slave 4
    slv4_read,   // AK09916 register `reg`, expected value under mask
    verify,      // every setting read back
  };
  Kind kind = Kind::wait;
  std::size_t index = 0;
  icm20948::Bank bank = icm20948::Bank::USER_BANK_0;
  std::uint8_t reg = 0;
  std::uint8_t value = 0;
  std::uint8_t mask = 0xFF;
  std::int64_t wait_ns = 0;
  std::string_view what;
};

// What follows from a configuration check_config() accepts.
struct Icm20948Rates {
  std::uint8_t rate_div = 0;      // GYRO_SMPLRT_DIV (and the accelerometer's divider)
  double odr_hz = 0.0;            // 1125 / (1 + rate_div)
  double exact_period_ns = 0.0;   // 1e9 / ODR: back-computed times do not accumulate rounding
  std::int64_t period_ns = 0;     // the same, rounded
  bool fifo_mode = false;         // read through the FIFO (else one direct burst per edge)
  ak09916::Mode mag_mode = ak09916::Mode::CONTINUOUS_100HZ;
};
Icm20948Rates icm20948_rates(const Icm20948Config& config);

// The configuration program: the settings (written, read back, re-checked) and the steps
// that write them in order with the actions and waits between, ending in the read-back;
// and the frame the configuration makes the chip deliver.
struct Icm20948Program {
  std::vector<Icm20948Setting> settings;
  std::vector<Icm20948Step> steps;
  std::size_t frame_bytes = 0;        // per sample: accel, gyro, temperature (+ AK09916 ST1..ST2)
  std::uint64_t frames_per_read = 1;  // FIFO mode: frames per read
};
// `mag_active`: configure the AK09916 (false after it failed to answer: stream without it).
Icm20948Program configuration_program(const Icm20948Config& config, const Icm20948Rates& rates, bool mag_active);

// "0x%02X" of a register value, for status messages.
std::string hex_byte(unsigned v);

}  // namespace physiod::drivers::imu
