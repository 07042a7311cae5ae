// A pseudo-terminal for serial-port tests: the test writes to the master as an analyser
// would, the code under test opens the slave path with the real termios driver.
#pragma once

#include <string>
#include <string_view>

namespace physiod::test {

class Pty {
 public:
  Pty();   // fails the test (ADD_FAILURE) if no pty can be made
  ~Pty();  // closes the master: a reader of the slave then sees EIO
  Pty(const Pty&) = delete;
  Pty& operator=(const Pty&) = delete;

  const std::string& slave_path() const { return slave_; }
  // Writes everything (waits while the pty's buffer is full, at most 2 s in all).
  bool write(std::string_view bytes);
  void close();

 private:
  int master_ = -1;
  std::string slave_;
};

}  // namespace physiod::test
