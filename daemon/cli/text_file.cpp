// Reading an input file whole, and writing an output file atomically (temp file + rename).
#include "daemon/cli/text_file.h"

#include <fcntl.h>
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

namespace {

// Writes all of `text` to `fd`; 0 or the errno of the failure.
int write_all(int fd, std::string_view text) {
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return errno;
    done += static_cast<std::size_t>(n);
  }
  return 0;
}

}  // namespace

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
  struct stat st {};
  const bool exists = ::stat(path.c_str(), &st) == 0;  // follows a symbolic link
  if (exists && S_ISDIR(st.st_mode)) return fail("is a directory", 0);
  if (exists && !S_ISREG(st.st_mode)) {
    // A device, FIFO or socket: written in place, never replaced.
    const int fd = ::open(path.c_str(), O_WRONLY | O_NOCTTY | O_CLOEXEC);
    if (fd < 0) return fail("cannot open it", errno);
    const int err = write_all(fd, text);
    if (::close(fd) != 0 && err == 0) return fail("close failed", errno);
    return err == 0 || fail("write failed", err);
  }
  // The link's target, so that the rename replaces the file and keeps the link.
  std::error_code ec;
  const std::filesystem::path target = exists ? std::filesystem::canonical(path, ec) : std::filesystem::path(path);
  if (ec) return fail("cannot resolve it", ec.value());
  std::string pattern = target.string() + ".tmp.XXXXXX";
  std::vector<char> name(pattern.begin(), pattern.end());
  name.push_back('\0');
  const int fd = ::mkstemp(name.data());
  if (fd < 0) return fail("cannot create a temporary file beside it", errno);
  const std::string tmp(name.data());
  // mkstemp creates 0600; an output file gets the usual mode (0666 less the umask), or
  // keeps the mode of the file it replaces.
  const mode_t mask = ::umask(0);
  ::umask(mask);
  ::fchmod(fd, exists ? (st.st_mode & 07777) : (0666 & ~mask));
  const auto abandon = [&](const char* what, int err) {
    ::close(fd);
    ::unlink(tmp.c_str());
    return fail(what, err);
  };
  if (const int err = write_all(fd, text); err != 0) return abandon("write failed", err);
  // The data reaches the disk before the rename makes it the file: a power cut then
  // leaves the old file or the whole new one, not an empty one.
  if (::fsync(fd) != 0) return abandon("fsync failed", errno);
  if (::close(fd) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    return fail("close failed", err);
  }
  if (::rename(tmp.c_str(), target.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    return fail("rename failed", err);
  }
  return true;
}

}  // namespace physiod::cli
