// systemd socket activation (sd_listen_fds(3)) without libsystemd: the listening socket
// that physiod.socket opened (port 80, which physiod itself may not bind: its unit leaves
// it no capability, CAP_NET_BIND_SERVICE included) is passed as file descriptor 3, with
// $LISTEN_PID naming this process and $LISTEN_FDS the count.
#pragma once

#include <optional>
#include <string>

namespace physiod::daemon {

struct ActivationSocket {
  int fd = -1;  // a listening TCP socket, close-on-exec
};

struct ActivationResult {
  std::optional<ActivationSocket> socket;  // none: physiod binds its configured address
  std::string error;                       // non-empty: systemd passed something unusable
};

// Reads and unsets LISTEN_PID, LISTEN_FDS and LISTEN_FDNAMES (so that a child process
// does not take them for its own). One passed descriptor that is a listening stream
// socket is the result; more than one, or one of another kind, is an error.
ActivationResult take_activation_socket();

}  // namespace physiod::daemon
