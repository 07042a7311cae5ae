// Reading an input file whole, and writing an output file atomically (temp file + rename).
#include "daemon/cli/text_file.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <vector>

namespace physiod::cli {

std::optional<std::string> read_input_file(const std::string& path, std::istream& in, std::string& error) {
  std::ostringstream s;
  if (path == "-") {
    s << in.rdbuf();
    return s.str();
  }
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    error = "cannot read '" + path + "': is a directory";
    return std::nullopt;
  }
  std::ifstream f(path, std::ios::binary);
  if (!f) {
    error = "cannot read '" + path + "': " + std::strerror(errno);
    return std::nullopt;
  }
  s << f.rdbuf();
  if (f.bad()) {
    error = "cannot read '" + path + "': read error";
    return std::nullopt;
  }
  return s.str();
}

bool write_file_atomically(const std::string& path, std::string_view text, std::ostream& out, std::string& error) {
  if (path == "-") {
    out << text << std::flush;
    if (!out) error = "cannot write to stdout";
    return static_cast<bool>(out);
  }
  const auto fail = [&](const std::string& what, int err) {
    error = "cannot write '" + path + "': " + what + (err != 0 ? std::string(": ") + std::strerror(err) : "");
    return false;
  };
  std::string pattern = path + ".tmp.XXXXXX";
  std::vector<char> name(pattern.begin(), pattern.end());
  name.push_back('\0');
  const int fd = ::mkstemp(name.data());
  if (fd < 0) return fail("cannot create a temporary file beside it", errno);
  const std::string tmp(name.data());
  // mkstemp creates 0600; an output file gets the usual mode (0666 less the umask).
  const mode_t mask = ::umask(0);
  ::umask(mask);
  ::fchmod(fd, 0666 & ~mask);
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int err = errno;
      ::close(fd);
      ::unlink(tmp.c_str());
      return fail("write failed", err);
    }
    done += static_cast<std::size_t>(n);
  }
  if (::close(fd) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    return fail("close failed", err);
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    return fail("rename failed", err);
  }
  return true;
}

}  // namespace physiod::cli
