// The system calls the i2c-dev backend (linux_i2c_bus.h) makes, behind a table of
// callables. This is the chosen test seam for that backend: the bus is given a Syscalls
// table (the real one by default), and tests give it one that decodes what the backend
// hands the kernel and routes it to a device model, so the backend's own message building
// (struct i2c_msg / i2c_rdwr_ioctl_data, Linux Documentation/i2c/dev-interface.rst) is
// what runs under test, not a copy of it.
//
// Why std::function members rather than plain function pointers: a fake needs state (the
// device it routes to, queued errnos, what it saw) and a callable carries it in its
// captures; a `void* context` would need a cast at every call and a lifetime nobody
// names. The cost (an indirect call) is nothing beside the syscall it stands for.
#pragma once

#include <linux/i2c-dev.h>
#include <linux/i2c.h>

#include <cstdint>
#include <deque>
#include <functional>
#include <string>
#include <vector>

#include "drivers/i2c/i2c_device.h"

namespace physiod::drivers::i2c {

// Each member behaves like the POSIX call of the same name: a result >= 0 on success,
// -1 with errno set on failure.
struct Syscalls {
  std::function<int(const char* path, int flags)> open;
  std::function<int(int fd)> close;
  std::function<int(int fd, unsigned long request, void* arg)> ioctl;
};

// ::open, ::close, ::ioctl.
Syscalls linux_syscalls();

// Test support: an i2c-dev adapter node with one I2cDevice at one 7-bit address, as the
// kernel would present it to the backend. open() of `path` gives a pretend descriptor;
// ioctl(I2C_FUNCS) reports `functionality`; ioctl(I2C_RDWR) decodes the message array,
// checks it the way the backend must build it (one write message, or a write then a
// read, same address, flags 0 / I2C_M_RD only, 1..8192 bytes, a buffer) and routes each
// message to the device: a write to on_write, a read to on_read (so a combined transfer
// is on_write then on_read with no STOP between, as i2c_device.h says). A message for
// another address fails with ENXIO (no acknowledge in the address phase, Linux
// Documentation/i2c/fault-codes.rst); a device's own failure is returned as the errno an
// adapter would give for it. Anything the backend should not have built is recorded in
// violations() and fails with EINVAL.
//
// table() calls back into this object: it must outlive the bus given the table.
// Thread-compatible (one owner thread).
class DeviceSyscalls {
 public:
  struct Options {
    std::string path = "/dev/i2c-1";
    // What I2C_FUNCS reports: a plain-I2C adapter with SMBus emulated on top of it.
    unsigned long functionality = I2C_FUNC_I2C | I2C_FUNC_SMBUS_EMUL;
  };
  // One struct i2c_msg of an I2C_RDWR as the kernel received it.
  struct Message {
    std::uint16_t address = 0;
    std::uint16_t flags = 0;   // 0 (write) or I2C_M_RD
    std::uint16_t length = 0;  // bytes
    std::vector<std::uint8_t> data;  // a write: the bytes sent; a read: the bytes the device returned
  };

  DeviceSyscalls(I2cDevice& device, std::uint8_t address, Options options);
  DeviceSyscalls(I2cDevice& device, std::uint8_t address) : DeviceSyscalls(device, address, Options{}) {}
  DeviceSyscalls(const DeviceSyscalls&) = delete;
  DeviceSyscalls& operator=(const DeviceSyscalls&) = delete;

  Syscalls table();

  // The next I2C_RDWR calls fail with these errnos, one each, in order, before the
  // device sees anything (a transfer the adapter aborted).
  void inject_errno(int errno_value) { injected_.push_back(errno_value); }

  int fd() const { return kFd; }            // the pretend descriptor open() returns
  int open_calls() const { return open_calls_; }
  int close_calls() const { return close_calls_; }
  int last_open_flags() const { return last_open_flags_; }
  bool is_open() const { return open_; }
  int funcs_calls() const { return funcs_calls_; }
  int rdwr_calls() const { return rdwr_calls_; }
  // Every I2C_RDWR that reached the device (not rejected, not injected), its messages in order.
  const std::vector<std::vector<Message>>& transfers() const { return transfers_; }
  const std::vector<std::string>& violations() const { return violations_; }

 private:
  // Far above what a test process has open, so a leak into the real close() is harmless.
  static constexpr int kFd = 1000;

  int do_open(const char* path, int flags);
  int do_close(int fd);
  int do_ioctl(int fd, unsigned long request, void* arg);
  int do_rdwr(const i2c_rdwr_ioctl_data* data);
  int violation(std::string what);

  I2cDevice& device_;
  std::uint8_t address_;
  Options options_;
  std::deque<int> injected_;
  bool open_ = false;
  int open_calls_ = 0;
  int close_calls_ = 0;
  int last_open_flags_ = 0;
  int funcs_calls_ = 0;
  int rdwr_calls_ = 0;
  std::vector<std::vector<Message>> transfers_;
  std::vector<std::string> violations_;
};

// The errno an i2c-dev adapter returns for a device model's failure (fault-codes.rst):
// no_ack -> EREMOTEIO, timeout -> ETIMEDOUT, bus_error -> EIO, device_gone -> ENODEV,
// unsupported -> EOPNOTSUPP, invalid -> EINVAL; none -> 0.
int errno_for(I2cError error);

}  // namespace physiod::drivers::i2c
