// The i2c-dev backend (see linux_i2c_bus.h). Linux Documentation/i2c/dev-interface.rst
// (I2C_FUNCS, I2C_RDWR) and Documentation/i2c/fault-codes.rst (what each errno means).
#include "drivers/i2c/linux_i2c_bus.h"

#include <fcntl.h>
#include <linux/i2c-dev.h>
#include <linux/i2c.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <utility>

#include "drivers/device_access.h"

namespace physiod::drivers::i2c {

namespace {

// "Remote I/O error (EREMOTEIO)": the text for people, the name for searching.
std::string errno_text(int e) {
  std::string s = std::strerror(e);
  if (const char* name = strerrorname_np(e)) s += std::string(" (") + name + ")";
  return s;
}

bool retryable(I2cError e) { return e == I2cError::bus_error || e == I2cError::timeout; }

}  // namespace

I2cError i2c_error_from_errno(int errno_value) {
  switch (errno_value) {
    case 0: return I2cError::none;
    case ENXIO:
    case EREMOTEIO: return I2cError::no_ack;
    case ETIMEDOUT: return I2cError::timeout;
    case EAGAIN:
    case EIO:
    case EPROTO:
    case EBUSY: return I2cError::bus_error;
    case ENODEV:
    case EBADF:
    case ENOENT: return I2cError::device_gone;
    case EOPNOTSUPP: return I2cError::unsupported;
    case EINVAL: return I2cError::invalid;
    default: return I2cError::bus_error;
  }
}

LinuxI2cBusOpened open_linux_i2c_bus(const std::string& path, const LinuxI2cBusOptions& options,
                                     const Syscalls& syscalls) {
  if (options.max_retries < 0)
    return {nullptr, path + ": max_retries must be >= 0, not " + std::to_string(options.max_retries)};
  const int fd = syscalls.open(path.c_str(), O_RDWR | O_CLOEXEC);
  if (fd < 0) {
    const int e = errno;
    std::string message = "cannot open " + path + ": " + std::strerror(e);
    if (e == ENOENT) message += " (is i2c-dev loaded / dtparam=i2c_arm=on?)";
    if (e == EACCES || e == EPERM) message += access_hint(path);
    return {nullptr, message};
  }
  unsigned long functionality = 0;
  if (syscalls.ioctl(fd, I2C_FUNCS, &functionality) < 0) {
    const int e = errno;
    syscalls.close(fd);
    return {nullptr, path + ": I2C_FUNCS failed: " + errno_text(e) + " (not an i2c-dev node?)"};
  }
  if ((functionality & I2C_FUNC_I2C) == 0) {
    syscalls.close(fd);
    char funcs[32];
    std::snprintf(funcs, sizeof funcs, "0x%08lx", functionality);
    return {nullptr, path + ": the adapter cannot do plain I2C transfers (no I2C_FUNC_I2C in functionality " +
                         funcs + "), which I2C_RDWR needs; an SMBus-only adapter cannot read this IMU"};
  }
  return {std::unique_ptr<LinuxI2cBus>(new LinuxI2cBus(fd, path, functionality, options, syscalls)), {}};
}

LinuxI2cBus::LinuxI2cBus(int fd, std::string path, unsigned long functionality, LinuxI2cBusOptions options,
                         Syscalls syscalls)
    : fd_(fd),
      path_(std::move(path)),
      functionality_(functionality),
      options_(options),
      syscalls_(std::move(syscalls)) {}

LinuxI2cBus::~LinuxI2cBus() { syscalls_.close(fd_); }

I2cStatus LinuxI2cBus::write_read(std::uint8_t address, std::span<const std::uint8_t> out,
                                  std::span<std::uint8_t> in) {
  I2cStatus status = in.empty() ? I2cStatus{I2cError::invalid, path_ + " " + address_text(address) +
                                                                   ": write_read with nothing to read"}
                                : transfer(address, out, in);
  counters_.count(status, out.size(), in.size());
  return status;
}

I2cStatus LinuxI2cBus::write(std::uint8_t address, std::span<const std::uint8_t> out) {
  I2cStatus status = transfer(address, out, {});
  counters_.count(status, out.size(), 0);
  return status;
}

// One write message, or a write and a read message, in one I2C_RDWR; `in` empty means
// a plain write.
I2cStatus LinuxI2cBus::transfer(std::uint8_t address, std::span<const std::uint8_t> out,
                                std::span<std::uint8_t> in) {
  const std::string where = path_ + " " + address_text(address);
  if (!is_device_address(address))
    return {I2cError::invalid, where + ": not a 7-bit device address (0x03..0x77)"};
  if (out.empty()) return {I2cError::invalid, where + ": empty write"};
  if (out.size() > kMaxMessageBytes || in.size() > kMaxMessageBytes)
    return {I2cError::unsupported, where + ": a message longer than " + std::to_string(kMaxMessageBytes) +
                                       " bytes (i2c-dev's limit)"};

  i2c_msg msgs[2] = {};
  msgs[0].addr = address;
  msgs[0].flags = 0;
  msgs[0].len = static_cast<std::uint16_t>(out.size());
  // The kernel only copies from a write message's buffer; i2c_msg has one non-const
  // pointer for both directions.
  msgs[0].buf = const_cast<std::uint8_t*>(out.data());
  msgs[1].addr = address;
  msgs[1].flags = I2C_M_RD;
  msgs[1].len = static_cast<std::uint16_t>(in.size());
  msgs[1].buf = in.data();
  i2c_rdwr_ioctl_data data{};
  data.msgs = msgs;
  data.nmsgs = in.empty() ? 1 : 2;

  const int attempts = 1 + options_.max_retries;
  I2cStatus status;
  for (int attempt = 1; attempt <= attempts; ++attempt) {
    if (attempt > 1) ++counters_.retries;
    const int r = syscalls_.ioctl(fd_, I2C_RDWR, &data);
    if (r == static_cast<int>(data.nmsgs)) return {};
    if (r >= 0) {
      // i2c_transfer() returns the number of messages done; fewer is an aborted transfer.
      status = {I2cError::bus_error, where + ": only " + std::to_string(r) + " of " + std::to_string(data.nmsgs) +
                                         " messages transferred"};
    } else {
      const int e = errno;
      status = {i2c_error_from_errno(e), where + ": " + (in.empty() ? "write" : "write_read") + ": " + errno_text(e)};
    }
    if (!retryable(status.error)) return status;
    if (attempt == attempts && attempts > 1) status.message += " (" + std::to_string(attempts) + " attempts)";
  }
  return status;
}

}  // namespace physiod::drivers::i2c
