// The boundary of a device thread (the gas analyser's, the IMU's): whatever its body
// throws is caught here, logged as one line naming the device, counted in health
// (FaultCounters::device_thread_exceptions), and the body is started again after a
// backoff, so that a bug met by one odd input costs a device restart, never the process
// (an exception leaving a std::thread calls std::terminate).
#pragma once

#include <chrono>
#include <exception>
#include <stop_token>
#include <string>

#include "api/fault_counters.h"
#include "daemon/log.h"

namespace physiod::daemon {

// Sleeps up to `d`, or less when a stop is requested.
void sleep_unless_stopped(std::stop_token stop, std::chrono::nanoseconds d);

// The backoff between restarts: as the gas reconnects, 0.5 s doubling to at most 5 s, so
// that a fault that repeats on every start neither spins a core nor floods the journal.
inline constexpr std::chrono::milliseconds kRestartFirst{500};
inline constexpr std::chrono::milliseconds kRestartMax{5000};

// Runs body(stop) until it returns (a stop was asked) or a stop is requested.
template <class Body>
void run_device_thread(std::stop_token stop, const std::string& device, Logger& log, api::FaultCounters& faults,
                       Body&& body) {
  std::chrono::milliseconds backoff = kRestartFirst;
  while (!stop.stop_requested()) {
    std::string what;
    try {
      body(stop);
      return;
    } catch (const std::exception& e) {
      what = e.what();
    } catch (...) {
      what = "an exception that is not a std::exception";
    }
    faults.count(faults.device_thread_exceptions);
    log.error("physiod: " + device + " thread: internal error: " + what + "; restarting it in " +
              std::to_string(backoff.count()) + " ms");
    sleep_unless_stopped(stop, backoff);
    backoff = std::min(2 * backoff, kRestartMax);
  }
}

}  // namespace physiod::daemon
