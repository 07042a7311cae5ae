// The i2c-dev backend of I2cBus: /dev/i2c-N, every transfer one ioctl(I2C_RDWR) (a
// combined write-then-read is two struct i2c_msg in one call, so the kernel issues a
// REPEATED START between them, which register reads need; Linux
// Documentation/i2c/dev-interface.rst). Requires I2C_FUNC_I2C (checked on open): SMBus-only
// adapters cannot do I2C_RDWR. errno is mapped to I2cError after Linux
// Documentation/i2c/fault-codes.rst; transient faults (bus_error, timeout) are retried a
// bounded number of times, an absent device (no_ack) never is, and everything is counted.
//
// The system calls go through a Syscalls table (syscalls.h): the chosen test seam.
// Thread-compatible, not thread-safe: one owner thread.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>

#include "drivers/i2c/i2c_bus.h"
#include "drivers/i2c/syscalls.h"

namespace physiod::drivers::i2c {

// The longest message i2c-dev accepts in I2C_RDWR (drivers/i2c/i2c-dev.c refuses more
// with EINVAL); i2c_msg.len is 16 bits anyway.
inline constexpr std::size_t kMaxMessageBytes = 8192;

struct LinuxI2cBusOptions {
  // Extra attempts after a bus_error or timeout (so at most 1 + max_retries ioctls per
  // transfer). Immediate: the errors retried are glitches (lost arbitration, a noise
  // spike), and a sleep would stall the sampling thread more than a repeat costs.
  int max_retries = 2;
};

class LinuxI2cBus;
struct LinuxI2cBusOpened {
  std::unique_ptr<LinuxI2cBus> bus;  // empty when the open failed
  std::string message;               // why: names the path, the system error and a hint
};

// Opens `path` (O_RDWR | O_CLOEXEC) and checks I2C_FUNCS for I2C_FUNC_I2C. The table is
// copied into the bus.
LinuxI2cBusOpened open_linux_i2c_bus(const std::string& path, const LinuxI2cBusOptions& options = {},
                                     const Syscalls& syscalls = linux_syscalls());

class LinuxI2cBus final : public I2cBus {
 public:
  ~LinuxI2cBus() override;
  LinuxI2cBus(const LinuxI2cBus&) = delete;
  LinuxI2cBus& operator=(const LinuxI2cBus&) = delete;

  I2cStatus write_read(std::uint8_t address, std::span<const std::uint8_t> out, std::span<std::uint8_t> in) override;
  I2cStatus write(std::uint8_t address, std::span<const std::uint8_t> out) override;
  std::string_view name() const override { return path_; }  // the path it was opened with

  const I2cCounters& counters() const { return counters_; }
  unsigned long functionality() const { return functionality_; }  // I2C_FUNCS bits

 private:
  friend LinuxI2cBusOpened open_linux_i2c_bus(const std::string& path, const LinuxI2cBusOptions& options,
                                              const Syscalls& syscalls);
  LinuxI2cBus(int fd, std::string path, unsigned long functionality, LinuxI2cBusOptions options, Syscalls syscalls);

  I2cStatus transfer(std::uint8_t address, std::span<const std::uint8_t> out, std::span<std::uint8_t> in);

  int fd_;
  std::string path_;
  unsigned long functionality_;
  LinuxI2cBusOptions options_;
  Syscalls syscalls_;
  I2cCounters counters_;
};

// The I2cError of an errno from ioctl(I2C_RDWR) (fault-codes.rst): ENXIO, EREMOTEIO ->
// no_ack; ETIMEDOUT -> timeout; EAGAIN, EIO, EPROTO, EBUSY -> bus_error; ENODEV, EBADF,
// ENOENT -> device_gone; EOPNOTSUPP -> unsupported; EINVAL -> invalid; 0 -> none; any
// other -> bus_error (retried: an unknown fault is treated as transient, but bounded).
I2cError i2c_error_from_errno(int errno_value);

}  // namespace physiod::drivers::i2c
