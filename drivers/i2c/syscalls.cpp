// The real system-call table and the i2c-dev adapter fake (see syscalls.h). The fake's
// checks are the kernel's own for I2C_RDWR (drivers/i2c/i2c-dev.c: at most
// I2C_RDWR_IOCTL_MAX_MSGS messages of at most 8192 bytes) narrowed to what the backend
// is meant to build.
#include "drivers/i2c/syscalls.h"

#include <fcntl.h>
#include <linux/i2c-dev.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <span>
#include <utility>

#include "drivers/i2c/linux_i2c_bus.h"

namespace physiod::drivers::i2c {

namespace {

std::string hex(unsigned value) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%02x", value);
  return buf;
}

}  // namespace

Syscalls linux_syscalls() {
  return Syscalls{
      .open = [](const char* path, int flags) { return ::open(path, flags); },
      .close = [](int fd) { return ::close(fd); },
      .ioctl = [](int fd, unsigned long request, void* arg) { return ::ioctl(fd, request, arg); },
  };
}

int errno_for(I2cError error) {
  switch (error) {
    case I2cError::none: return 0;
    case I2cError::no_ack: return EREMOTEIO;
    case I2cError::timeout: return ETIMEDOUT;
    case I2cError::bus_error: return EIO;
    case I2cError::device_gone: return ENODEV;
    case I2cError::unsupported: return EOPNOTSUPP;
    case I2cError::invalid: return EINVAL;
  }
  return EIO;
}

DeviceSyscalls::DeviceSyscalls(I2cDevice& device, std::uint8_t address, Options options)
    : device_(device), address_(address), options_(std::move(options)) {}

Syscalls DeviceSyscalls::table() {
  return Syscalls{
      .open = [this](const char* path, int flags) { return do_open(path, flags); },
      .close = [this](int fd) { return do_close(fd); },
      .ioctl = [this](int fd, unsigned long request, void* arg) { return do_ioctl(fd, request, arg); },
  };
}

int DeviceSyscalls::do_open(const char* path, int flags) {
  ++open_calls_;
  last_open_flags_ = flags;
  if (path == nullptr || options_.path != path) {
    errno = ENOENT;
    return -1;
  }
  open_ = true;
  return kFd;
}

int DeviceSyscalls::do_close(int fd) {
  ++close_calls_;
  if (fd != kFd || !open_) {
    violation("close of descriptor " + std::to_string(fd) + " that is not open");
    errno = EBADF;
    return -1;
  }
  open_ = false;
  return 0;
}

int DeviceSyscalls::violation(std::string what) {
  violations_.push_back(std::move(what));
  errno = EINVAL;
  return -1;
}

int DeviceSyscalls::do_ioctl(int fd, unsigned long request, void* arg) {
  if (fd != kFd || !open_) {
    violation("ioctl on descriptor " + std::to_string(fd) + " that is not open");
    errno = EBADF;
    return -1;
  }
  if (request == I2C_FUNCS) {
    ++funcs_calls_;
    if (arg == nullptr) return violation("I2C_FUNCS without a result pointer");
    *static_cast<unsigned long*>(arg) = options_.functionality;
    return 0;
  }
  if (request == I2C_RDWR) {
    ++rdwr_calls_;
    if (arg == nullptr) return violation("I2C_RDWR without i2c_rdwr_ioctl_data");
    return do_rdwr(static_cast<const i2c_rdwr_ioctl_data*>(arg));
  }
  violation("unexpected ioctl request " + hex(static_cast<unsigned>(request)));
  errno = ENOTTY;
  return -1;
}

int DeviceSyscalls::do_rdwr(const i2c_rdwr_ioctl_data* data) {
  // The shape first: nothing reaches the device from a malformed request.
  if (data->msgs == nullptr) return violation("I2C_RDWR with a null message array");
  if (data->nmsgs < 1 || data->nmsgs > 2)
    return violation("I2C_RDWR with " + std::to_string(data->nmsgs) + " messages (the backend builds 1 or 2)");
  const std::span<const i2c_msg> msgs(data->msgs, data->nmsgs);
  for (std::size_t i = 0; i < msgs.size(); ++i) {
    const i2c_msg& m = msgs[i];
    const std::string which = "message " + std::to_string(i) + ": ";
    if (m.flags != 0 && m.flags != I2C_M_RD) return violation(which + "flags " + hex(m.flags) + " (only 0 or I2C_M_RD)");
    if (m.len == 0 || m.len > kMaxMessageBytes) return violation(which + "length " + std::to_string(m.len));
    if (m.buf == nullptr) return violation(which + "null buffer");
    if (m.addr != msgs[0].addr) return violation(which + "address " + hex(m.addr) + " differs from message 0's");
  }
  if (msgs[0].flags != 0) return violation("message 0 is a read (a transfer starts with the register address written)");
  if (msgs.size() == 2 && msgs[1].flags != I2C_M_RD) return violation("message 1 of 2 is not a read");

  if (!injected_.empty()) {
    errno = injected_.front();
    injected_.pop_front();
    return -1;
  }
  if (msgs[0].addr != address_) {
    errno = ENXIO;
    return -1;
  }
  std::vector<Message> seen;
  for (const i2c_msg& m : msgs) {
    const std::span<std::uint8_t> bytes(m.buf, m.len);
    const I2cStatus st = (m.flags & I2C_M_RD) ? device_.on_read(bytes) : device_.on_write(bytes);
    if (!st) {
      errno = errno_for(st.error);
      return -1;
    }
    seen.push_back(Message{m.addr, m.flags, m.len, std::vector<std::uint8_t>(bytes.begin(), bytes.end())});
  }
  transfers_.push_back(std::move(seen));
  return static_cast<int>(msgs.size());
}

}  // namespace physiod::drivers::i2c
