// The device threads' interruptible sleep (see device_thread.h).
#include "daemon/device_thread.h"

#include <condition_variable>
#include <mutex>

namespace physiod::daemon {

void sleep_unless_stopped(std::stop_token stop, std::chrono::nanoseconds d) {
  std::mutex m;
  std::condition_variable_any cv;
  std::unique_lock lock(m);
  cv.wait_for(lock, stop, d, [] { return false; });
}

}  // namespace physiod::daemon
