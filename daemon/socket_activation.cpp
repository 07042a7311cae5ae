// sd_listen_fds(3)'s protocol, read by hand (physiod links no libsystemd).
#include "daemon/socket_activation.h"

#include <fcntl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <charconv>
#include <cstdlib>
#include <optional>
#include <string_view>

namespace physiod::daemon {
namespace {

// sd_listen_fds(3): the first passed descriptor is SD_LISTEN_FDS_START.
constexpr int kFirstPassedFd = 3;
// A bound on what a unit file could mean (physiod.socket passes two: ports 80 and 443).
constexpr long kMostPassedFds = 16;

std::optional<long> env_number(const char* name) {
  const char* text = std::getenv(name);
  if (!text) return std::nullopt;
  const std::string_view s(text);
  long value = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (ec != std::errc() || end != s.data() + s.size()) return std::nullopt;
  return value;
}

}  // namespace

ActivationResult take_activation_sockets() {
  const std::optional<long> pid = env_number("LISTEN_PID");
  const std::optional<long> count = env_number("LISTEN_FDS");
  unsetenv("LISTEN_PID");
  unsetenv("LISTEN_FDS");
  unsetenv("LISTEN_FDNAMES");
  // Descriptors meant for another process (LISTEN_PID is the one systemd started) are not ours.
  if (!pid || !count || *pid != static_cast<long>(getpid()) || *count <= 0) return {};
  if (*count > kMostPassedFds)
    return {{}, "socket activation passed " + std::to_string(*count) + " sockets; physiod takes at most " +
                    std::to_string(kMostPassedFds)};
  ActivationResult result;
  for (int fd = kFirstPassedFd; fd < kFirstPassedFd + *count; ++fd) {
    int type = 0, listening = 0;
    socklen_t len = sizeof type;
    const bool stream = getsockopt(fd, SOL_SOCKET, SO_TYPE, &type, &len) == 0 && type == SOCK_STREAM;
    len = sizeof listening;
    const bool accepts = getsockopt(fd, SOL_SOCKET, SO_ACCEPTCONN, &listening, &len) == 0 && listening;
    if (!stream || !accepts)
      return {{}, "socket activation passed descriptor " + std::to_string(fd) +
                      ", which is not a listening stream socket (physiod.socket takes ListenStream= only)"};
    fcntl(fd, F_SETFD, FD_CLOEXEC);
    result.sockets.push_back(ActivationSocket{fd});
  }
  return result;
}

}  // namespace physiod::daemon
