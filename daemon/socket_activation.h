// systemd socket activation (sd_listen_fds(3)) without libsystemd: the listening socket
// sockets that physiod.socket opened (ports 80 and 443, which physiod itself may not bind:
// its unit leaves it no capability, CAP_NET_BIND_SERVICE included) are passed as file
// descriptors 3, 4, ..., with $LISTEN_PID naming this process and $LISTEN_FDS the count.
// Every socket serves HTTP and, when TLS is configured, HTTPS alike (the first bytes of a
// connection say which), so physiod needs no names for them.
#pragma once

#include <string>
#include <vector>

namespace physiod::daemon {

struct ActivationSocket {
  int fd = -1;  // a listening TCP socket, close-on-exec
};

struct ActivationResult {
  std::vector<ActivationSocket> sockets;  // empty: physiod binds its configured address
  std::string error;                      // non-empty: systemd passed something unusable
};

// Reads and unsets LISTEN_PID, LISTEN_FDS and LISTEN_FDNAMES (so that a child process
// does not take them for its own). The passed descriptors, each a listening stream
// socket, are the result; one of another kind is an error.
ActivationResult take_activation_sockets();

}  // namespace physiod::daemon
