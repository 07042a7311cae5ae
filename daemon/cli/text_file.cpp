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
#include <utility>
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

std::optional<OutputFile> OutputFile::open(const std::string& path, std::ostream& out, std::string& error) {
  if (path == "-") return OutputFile(path, &out, -1, {});
  const auto fail = [&](const std::string& what, int err) {
    error = "cannot write '" + path + "': " + what + (err != 0 ? std::string(": ") + std::strerror(err) : "");
    return std::nullopt;
  };
  struct stat st {};
  const bool exists = ::stat(path.c_str(), &st) == 0;  // follows a symbolic link
  if (exists && S_ISDIR(st.st_mode)) return fail("is a directory", 0);
  if (exists && !S_ISREG(st.st_mode)) {
    // A device, FIFO or socket: written in place, never replaced.
    const int fd = ::open(path.c_str(), O_WRONLY | O_NOCTTY | O_CLOEXEC);
    if (fd < 0) return fail("cannot open it", errno);
    return OutputFile(path, nullptr, fd, {});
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
  // mkstemp creates 0600; an output file gets the usual mode (0666 less the umask), or
  // keeps the mode of the file it replaces.
  const mode_t mask = ::umask(0);
  ::umask(mask);
  ::fchmod(fd, exists ? (st.st_mode & 07777) : (0666 & ~mask));
  OutputFile file(path, nullptr, fd, std::string(name.data()));
  file.target_ = target.string();
  return file;
}

OutputFile::OutputFile(OutputFile&& other) noexcept
    : path_(std::move(other.path_)),
      out_(other.out_),
      fd_(std::exchange(other.fd_, -1)),
      tmp_(std::move(other.tmp_)),
      target_(std::move(other.target_)) {
  other.tmp_.clear();
}

OutputFile::~OutputFile() {
  if (fd_ >= 0) ::close(fd_);
  if (!tmp_.empty()) ::unlink(tmp_.c_str());
}

bool OutputFile::fail(const std::string& what, int err, std::string& error) {
  error = "cannot write '" + path_ + "': " + what + (err != 0 ? std::string(": ") + std::strerror(err) : "");
  return false;
}

bool OutputFile::write(std::string_view piece, std::string& error) {
  if (out_) {
    *out_ << piece;
    if (!*out_) error = "cannot write to stdout";
    return static_cast<bool>(*out_);
  }
  const int err = write_all(fd_, piece);
  return err == 0 || fail("write failed", err, error);
}

bool OutputFile::commit(std::string& error) {
  if (out_) {
    *out_ << std::flush;
    if (!*out_) error = "cannot write to stdout";
    return static_cast<bool>(*out_);
  }
  // The data reaches the disk before the rename makes it the file: a power cut then
  // leaves the old file or the whole new one, not an empty one.
  if (!tmp_.empty() && ::fsync(fd_) != 0) return fail("fsync failed", errno, error);
  const int closed = ::close(std::exchange(fd_, -1));
  if (closed != 0) return fail("close failed", errno, error);
  if (tmp_.empty()) return true;
  if (::rename(tmp_.c_str(), target_.c_str()) != 0) return fail("rename failed", errno, error);
  tmp_.clear();
  return true;
}

bool write_file_atomically(const std::string& path, std::string_view text, std::ostream& out, std::string& error) {
  std::optional<OutputFile> file = OutputFile::open(path, out, error);
  return file && file->write(text, error) && file->commit(error);
}

}  // namespace physiod::cli
