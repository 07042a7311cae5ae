// Reading and creating the token file (see token_file.h).
#include "daemon/token_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "api/bearer.h"
#include "daemon/random_token.h"

namespace physiod::daemon {
namespace fs = std::filesystem;

namespace {

constexpr mode_t kTokenMode = 0600;       // owner read and write only
constexpr mode_t kOthersBits = 0077;      // group and other permission bits
constexpr std::size_t kReadLimit = 4096;  // more than any token (api::kMaxTokenChars) and its line break

// Closes a file descriptor at the end of a scope.
class Fd {
 public:
  explicit Fd(int fd) : fd_(fd) {}
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  ~Fd() {
    if (fd_ >= 0) ::close(fd_);
  }
  int get() const { return fd_; }

 private:
  int fd_;
};

std::string system_error(const std::string& what, const fs::path& file) {
  return what + " " + file.string() + ": " + std::strerror(errno);
}

TokenFile refused(std::string message) { return {TokenFileStatus::refused, {}, std::move(message)}; }

std::string octal_mode(mode_t mode) {
  char text[8];
  std::snprintf(text, sizeof text, "%04o", static_cast<unsigned>(mode & 07777));
  return text;
}

bool write_all(int fd, const std::string& text) {
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return false;
    done += static_cast<std::size_t>(n);
  }
  return true;
}

}  // namespace

TokenFile read_token_file(const fs::path& file) {
  const Fd fd(::open(file.c_str(), O_RDONLY | O_CLOEXEC));
  if (fd.get() < 0) {
    if (errno == ENOENT) return {TokenFileStatus::missing, {}, "no token file " + file.string()};
    return refused(system_error("cannot open the token file", file));
  }
  // The mode of what was opened, not of the path (no window to swap the file in between).
  struct stat st {};
  if (::fstat(fd.get(), &st) != 0) return refused(system_error("cannot stat the token file", file));
  if (!S_ISREG(st.st_mode)) return refused("the token file " + file.string() + " is not a regular file");
  if ((st.st_mode & kOthersBits) != 0)
    return refused("the token file " + file.string() + " has mode " + octal_mode(st.st_mode) +
                   ": others may read it; run 'chmod 600 " + file.string() + "'");
  std::string text(kReadLimit, '\0');
  std::size_t got = 0;
  while (got < text.size()) {
    const ssize_t n = ::read(fd.get(), text.data() + got, text.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return refused(system_error("cannot read the token file", file));
    if (n == 0) break;
    got += static_cast<std::size_t>(n);
  }
  text.resize(got);
  // The first line; an editor's trailing line break (or CR LF) is not part of it.
  text = text.substr(0, text.find('\n'));
  if (!text.empty() && text.back() == '\r') text.pop_back();
  if (const std::string e = api::token_syntax_error(text); !e.empty())
    return refused("the token file " + file.string() + " holds no valid token: " + e);
  return {TokenFileStatus::ok, std::move(text), {}};
}

TokenFile create_token_file(const fs::path& file) {
  const RandomToken t = random_token();
  if (!t.token) return refused("cannot make a token for " + file.string() + ": " + t.error);
  const fs::path folder = file.has_parent_path() ? file.parent_path() : fs::path(".");
  std::string temp = (folder / (file.filename().string() + ".XXXXXX")).string();
  // mkstemp creates the file 0600 (POSIX.1-2008), the umask only taking bits away.
  const Fd fd(::mkostemp(temp.data(), O_CLOEXEC));
  if (fd.get() < 0) return refused(system_error("cannot create a temporary file in", folder));
  const auto fail = [&](const std::string& what) {
    TokenFile r = refused(system_error(what, temp));
    ::unlink(temp.c_str());
    return r;
  };
  if (::fchmod(fd.get(), kTokenMode) != 0) return fail("cannot chmod");
  if (!write_all(fd.get(), *t.token + "\n")) return fail("cannot write");
  if (::fsync(fd.get()) != 0) return fail("cannot fsync");
  if (::rename(temp.c_str(), file.c_str()) != 0) return fail("cannot rename into place");
  const Fd dir(::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC));
  if (dir.get() < 0 || ::fsync(dir.get()) != 0) return refused(system_error("cannot fsync the folder", folder));
  return {TokenFileStatus::ok, *t.token, {}};
}

}  // namespace physiod::daemon
