// The systemd notify protocol (sd_notify(3)) without libsystemd: datagrams of
// "KEY=value" lines to the AF_UNIX socket named by $NOTIFY_SOCKET ('@' = abstract
// namespace). Without $NOTIFY_SOCKET every call is a no-op.
#pragma once

#include <chrono>
#include <optional>
#include <string>
#include <string_view>

namespace physiod::daemon {

class Notifier {
 public:
  // Reads NOTIFY_SOCKET, WATCHDOG_USEC and WATCHDOG_PID from the environment.
  Notifier();
  ~Notifier();
  Notifier(const Notifier&) = delete;
  Notifier& operator=(const Notifier&) = delete;

  bool enabled() const { return fd_ >= 0; }
  // Returns false if the datagram could not be sent (logged by the caller).
  bool send(std::string_view state) const;

  // Half of WATCHDOG_USEC when systemd asks for a watchdog for this process.
  std::optional<std::chrono::microseconds> watchdog_interval() const { return watchdog_interval_; }

 private:
  int fd_ = -1;
  std::string address_;  // sockaddr_un path, leading '\0' when abstract
  std::optional<std::chrono::microseconds> watchdog_interval_;
};

}  // namespace physiod::daemon
