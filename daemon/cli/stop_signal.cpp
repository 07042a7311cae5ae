// SIGINT/SIGTERM flag for physio's long-running subcommands (see stop_signal.h).
#include "daemon/cli/stop_signal.h"

#include <atomic>
#include <csignal>

namespace physiod::cli {

namespace {
// The one state a signal handler may touch: lock-free, so async-signal-safe.
std::atomic<bool> stop{false};
static_assert(std::atomic<bool>::is_always_lock_free);
extern "C" void on_stop_signal(int) { stop = true; }
}  // namespace

void install_stop_handlers() {
  stop = false;
  std::signal(SIGINT, on_stop_signal);
  std::signal(SIGTERM, on_stop_signal);
}

bool stop_requested() { return stop; }

}  // namespace physiod::cli
