// termios serial port (see termios_port.h).
#include "drivers/serial/termios_port.h"

#include <fcntl.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <utility>

#include "drivers/device_access.h"

namespace physiod::drivers::serial {

namespace {

struct BaudRate {
  int baud;
  speed_t code;
};

constexpr BaudRate kBaudRates[] = {
    {1200, B1200},     {2400, B2400},     {4800, B4800},     {9600, B9600},     {19200, B19200},
    {38400, B38400},   {57600, B57600},   {115200, B115200}, {230400, B230400}, {460800, B460800},
    {500000, B500000}, {576000, B576000}, {921600, B921600}, {1000000, B1000000}, {1152000, B1152000},
    {1500000, B1500000}, {2000000, B2000000}, {2500000, B2500000}, {3000000, B3000000}, {3500000, B3500000},
    {4000000, B4000000},
};

std::string errno_text(int e) { return std::strerror(e); }

// Unix98 pseudo-terminal slaves have major numbers 136..143 (Linux devices.txt); they
// cannot be opened exclusively by a test harness and a simulator both, and need no lock.
bool is_pty(int fd) {
  struct stat st {};
  if (fstat(fd, &st) != 0 || !S_ISCHR(st.st_mode)) return false;
  const unsigned major_number = (static_cast<unsigned>(st.st_rdev) >> 8) & 0xfff;
  return major_number >= 136 && major_number <= 143;
}

class TermiosPort final : public Port {
 public:
  TermiosPort(int fd, std::string path) : fd_(fd), path_(std::move(path)) {}
  ~TermiosPort() override {
    if (fd_ >= 0) ::close(fd_);
  }
  TermiosPort(const TermiosPort&) = delete;
  TermiosPort& operator=(const TermiosPort&) = delete;

  ReadResult read(std::span<std::uint8_t> buffer) override {
    while (true) {
      const ssize_t n = ::read(fd_, buffer.data(), buffer.size());
      if (n > 0) return {ReadStatus::data, static_cast<std::size_t>(n), {}};
      if (n == 0) return {ReadStatus::lost, 0, path_ + ": end of file (device closed)"};
      if (errno == EINTR) continue;
      if (errno == EAGAIN || errno == EWOULDBLOCK) return {ReadStatus::would_block, 0, {}};
      // EIO: a pty whose master closed, or a USB-serial adapter unplugged; ENODEV/ENXIO: gone.
      return {ReadStatus::lost, 0, path_ + ": " + errno_text(errno)};
    }
  }
  int fd() const override { return fd_; }
  const std::string& path() const override { return path_; }

 private:
  int fd_;
  std::string path_;
};

}  // namespace

bool is_standard_baud(int baud) {
  for (const BaudRate& b : kBaudRates)
    if (b.baud == baud) return true;
  return false;
}

PortOpened open_termios_port(const PortOptions& options) {
  speed_t speed = 0;
  for (const BaudRate& b : kBaudRates)
    if (b.baud == options.baud) speed = b.code;
  if (speed == 0) return {nullptr, "baud rate " + std::to_string(options.baud) + " is not a standard rate"};

  const int fd = ::open(options.path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    const int e = errno;
    return {nullptr, "cannot open " + options.path + ": " + errno_text(e) +
                         (e == EACCES || e == EPERM ? access_hint(options.path) : std::string())};
  }
  auto fail = [&](const char* what) {
    const int e = errno;
    ::close(fd);
    return PortOpened{nullptr, options.path + ": " + what + ": " + errno_text(e)};
  };
  if (!isatty(fd)) return fail("not a terminal device");
  if (!is_pty(fd) && ioctl(fd, TIOCEXCL) != 0) return fail("cannot open exclusively (TIOCEXCL)");

  termios tio{};
  if (tcgetattr(fd, &tio) != 0) return fail("tcgetattr");
  cfmakeraw(&tio);                        // no echo, no line editing, no CR/LF translation
  tio.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | PARENB | CRTSCTS | CSIZE);
  tio.c_cflag |= CS8 | CLOCAL | CREAD;     // 8N1, ignore modem lines, enable the receiver
  // VMIN = 1: with O_NONBLOCK an empty buffer is EAGAIN and read() == 0 means hang-up.
  // (VMIN = 0 would make an empty buffer read as 0 bytes, indistinguishable from EOF.)
  tio.c_cc[VMIN] = 1;
  tio.c_cc[VTIME] = 0;
  if (cfsetispeed(&tio, speed) != 0 || cfsetospeed(&tio, speed) != 0) return fail("cfsetspeed");
  if (tcsetattr(fd, TCSANOW, &tio) != 0) return fail("tcsetattr");
  if (tcflush(fd, TCIFLUSH) != 0) return fail("tcflush");
  return {std::make_unique<TermiosPort>(fd, options.path), ""};
}

}  // namespace physiod::drivers::serial
