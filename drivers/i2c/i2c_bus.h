// An I2C bus as the IMU drivers need it: a combined write-then-read transfer with a
// repeated start (register address out, data in, one bus transaction: the way every
// register-mapped sensor is read) and a plain write (register address + data). The Linux
// i2c-dev backend (linux_i2c_bus.h) is the real one; the simulated bus (simulated_bus.h)
// carries device models (drivers/imu/icm20948/icm20948_model.h) for tests and the
// daemon's --simulate mode. A driver is given a bus (I2cBus&), it never is one.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

namespace physiod::drivers::i2c {

// What can go wrong on a transfer, as small as the callers need to tell apart.
enum class I2cError {
  none,
  no_ack,       // the address or a data byte was not acknowledged (ENXIO, EREMOTEIO): absent, busy, wrong address
  timeout,      // the controller gave up (ETIMEDOUT): a slave holding SCL/SDA, a stuck bus
  bus_error,    // arbitration lost, a protocol error (EAGAIN, EIO, EPROTO): retry may help
  device_gone,  // the bus adapter itself vanished (ENODEV, EBADF after unplug)
  unsupported,  // the adapter cannot do this transfer (no I2C_FUNC_I2C, too long)
  invalid,      // a bad argument (address out of 7-bit range, empty transfer)
};
std::string_view to_string(I2cError e);

struct I2cStatus {
  I2cError error = I2cError::none;
  std::string message;  // what the system or the model said; empty when none
  explicit operator bool() const { return error == I2cError::none; }
};

// 7-bit addresses a device may have: 0x00..0x02 and 0x78..0x7F are reserved (general
// call, CBUS, 10-bit prefix, ...; NXP UM10204 section 3.1.12).
inline constexpr std::uint8_t kFirstDeviceAddress = 0x03;
inline constexpr std::uint8_t kLastDeviceAddress = 0x77;
constexpr bool is_device_address(std::uint8_t address) {
  return address >= kFirstDeviceAddress && address <= kLastDeviceAddress;
}
// "0x68": how addresses appear in messages.
std::string address_text(std::uint8_t address);

// What a bus did since it was made, the same for every backend. `transfers` counts
// write_read and write calls; `retries` the repeated attempts inside them (i2c-dev only);
// the error fields count transfers that finally failed with that error, so
// transfers - failed() succeeded; the byte counts are the payload of the ones that
// succeeded (the address byte not included).
struct I2cCounters {
  std::uint64_t transfers = 0;
  std::uint64_t retries = 0;
  std::uint64_t no_ack = 0;
  std::uint64_t timeout = 0;
  std::uint64_t bus_error = 0;
  std::uint64_t device_gone = 0;
  std::uint64_t unsupported = 0;
  std::uint64_t invalid = 0;
  std::uint64_t bytes_written = 0;
  std::uint64_t bytes_read = 0;

  // One finished transfer: its outcome and, when it succeeded, its payload.
  void count(const I2cStatus& status, std::size_t written, std::size_t read);
  std::uint64_t failed() const { return no_ack + timeout + bus_error + device_gone + unsupported + invalid; }
};

class I2cBus {
 public:
  virtual ~I2cBus() = default;
  // START, address+W, `out`, REPEATED START, address+R, `in`, STOP. `out` non-empty.
  virtual I2cStatus write_read(std::uint8_t address, std::span<const std::uint8_t> out, std::span<std::uint8_t> in) = 0;
  // START, address+W, `out`, STOP.
  virtual I2cStatus write(std::uint8_t address, std::span<const std::uint8_t> out) = 0;
  virtual std::string_view name() const = 0;  // "/dev/i2c-1", "simulated"
};

}  // namespace physiod::drivers::i2c
