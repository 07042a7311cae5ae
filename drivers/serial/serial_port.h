// A serial port as the gas driver needs it: open, non-blocking reads, a file descriptor to
// wait on, close. The termios backend (termios_port.h) is the real one; tests use it on
// pseudo-terminals, so the same code path runs in CI as on the gateway.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>

namespace physiod::drivers::serial {

struct PortOptions {
  std::string path;   // /dev/ttyUSB0, /dev/serial/by-id/..., a pty, or a symlink to one
  int baud = 115200;  // one of the standard POSIX rates (termios_port.cpp lists them)
};

enum class ReadStatus {
  data,         // n bytes read
  would_block,  // nothing now
  lost,         // the device is gone (EOF, EIO, ENODEV, ENXIO: unplugged, writer closed)
};

struct ReadResult {
  ReadStatus status = ReadStatus::would_block;
  std::size_t n = 0;
  std::string message;  // for lost: what the system said
};

class Port {
 public:
  virtual ~Port() = default;
  virtual ReadResult read(std::span<std::uint8_t> buffer) = 0;
  virtual int fd() const = 0;  // for poll(); readable means read() has something to say
  virtual const std::string& path() const = 0;
};

struct PortOpened {
  std::unique_ptr<Port> port;  // empty when the open failed
  std::string message;         // why (names the path and the system error)
};

}  // namespace physiod::drivers::serial
