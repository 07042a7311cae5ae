// Pseudo-terminal for serial-port tests (see pty.h).
#include "tests/support/pty.h"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <gtest/gtest.h>

namespace physiod::test {

Pty::Pty() {
  master_ = posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  char name[128];
  if (master_ < 0 || grantpt(master_) != 0 || unlockpt(master_) != 0 || ptsname_r(master_, name, sizeof name) != 0) {
    ADD_FAILURE() << "cannot create a pseudo-terminal";
    return;
  }
  slave_ = name;
  // Raw mode from the start, so that nothing is echoed or translated before the code
  // under test configures the port itself.
  if (const int s = ::open(name, O_RDWR | O_NOCTTY | O_CLOEXEC); s >= 0) {
    termios tio{};
    if (tcgetattr(s, &tio) == 0) {
      cfmakeraw(&tio);
      tcsetattr(s, TCSANOW, &tio);
    }
    ::close(s);
  }
}

Pty::~Pty() { close(); }

void Pty::close() {
  if (master_ >= 0) ::close(master_);
  master_ = -1;
}

bool Pty::write(std::string_view bytes) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(2);
  while (!bytes.empty()) {
    const ssize_t n = ::write(master_, bytes.data(), bytes.size());
    if (n > 0) {
      bytes.remove_prefix(static_cast<std::size_t>(n));
      continue;
    }
    if (n < 0 && errno != EAGAIN && errno != EINTR) return false;
    if (std::chrono::steady_clock::now() > deadline) return false;
    pollfd p{master_, POLLOUT, 0};
    ::poll(&p, 1, 10);
  }
  return true;
}

}  // namespace physiod::test
