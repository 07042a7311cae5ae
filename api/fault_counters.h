// What physiod caught at the boundaries where outside input meets it (each HTTP
// connection, each watch connection, the event loop, the device threads), counted for
// health (GET /api/v1/health, "faults"). A boundary that catches an exception answers
// what it still can (400/500), closes its connection or restarts its device, logs one
// line, and counts it here: the process never terminates on one bad input.
// Thread-safe: the counters are atomics, written from any thread.
#pragma once

#include <atomic>
#include <cstdint>

namespace physiod::api {

struct FaultCounters {
  std::atomic<std::uint64_t> http_requests{0};           // requests read whole and routed
  std::atomic<std::uint64_t> http_malformed{0};          // refused by the parser: 400, 413, 431
  std::atomic<std::uint64_t> http_internal_errors{0};    // an exception while routing: 500
  std::atomic<std::uint64_t> watch_errors{0};            // an exception in a watch connection
  std::atomic<std::uint64_t> event_loop_exceptions{0};   // caught by the event loop's last guard
  std::atomic<std::uint64_t> device_thread_exceptions{0};  // caught in the gas or IMU thread

  void count(std::atomic<std::uint64_t>& c) { c.fetch_add(1, std::memory_order_relaxed); }
};

// A snapshot of FaultCounters for a report.
struct FaultReport {
  std::uint64_t http_requests = 0, http_malformed = 0, http_internal_errors = 0, watch_errors = 0,
                event_loop_exceptions = 0, device_thread_exceptions = 0;
};

inline FaultReport snapshot(const FaultCounters& c) {
  const auto r = [](const std::atomic<std::uint64_t>& a) { return a.load(std::memory_order_relaxed); };
  return {r(c.http_requests),         r(c.http_malformed),        r(c.http_internal_errors),
          r(c.watch_errors),          r(c.event_loop_exceptions), r(c.device_thread_exceptions)};
}

}  // namespace physiod::api
