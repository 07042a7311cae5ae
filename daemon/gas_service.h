// The gas analyser inside physiod: runs the reader (drivers/gas/gas_reader.h) on its own
// thread, and in --simulate mode the simulated analyser (simulated_analyser.h) on a pty
// next to it, so that simulated breaths travel through the real termios driver. Logs
// state changes and warnings, and keeps the device status and the recent breaths for the
// API. An exception in the thread is caught at its boundary (device_thread.h): logged,
// counted, and the loop started again. Stops within one poll interval (20 ms) of
// destruction.
#pragma once

#include <deque>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "api/fault_counters.h"
#include "api/watch_hub.h"
#include "daemon/log.h"
#include "daemon/simulated_analyser.h"
#include "drivers/device_state.h"
#include "drivers/gas/gas_reader.h"

namespace physiod::daemon {

struct GasServiceCreated;

class GasService {
 public:
  // Refuses a reader that cannot be configured (unknown protocol, bad column map) or a
  // simulator that cannot open its pty; the message names the configuration key.
  // `watch` (may be null) gets a "breath" frame per breath and a "status" frame per
  // state change.
  static std::unique_ptr<GasService> create(drivers::gas::GasReaderOptions options,
                                            std::optional<SimulatedAnalyserOptions> simulator, Logger& log,
                                            api::FaultCounters& faults, api::WatchHub* watch,
                                            std::string& error);
  ~GasService();
  GasService(const GasService&) = delete;
  GasService& operator=(const GasService&) = delete;

  drivers::DeviceStatus status() const;
  std::vector<signal::BreathRecord> recent_breaths() const;  // oldest first, at most kRecent

  static constexpr std::size_t kRecent = 600;  // about 30 min of breaths

 private:
  GasService(drivers::gas::GasReader reader, std::optional<SimulatedAnalyser> simulator, Logger& log,
             api::FaultCounters& faults, api::WatchHub* watch);
  void run(std::stop_token stop);
  void poll_once();

  Logger& log_;
  api::FaultCounters& faults_;
  api::WatchHub* const watch_;
  drivers::gas::GasReader reader_;             // the thread's only
  std::optional<SimulatedAnalyser> simulator_; // the thread's only
  const bool simulated_;
  mutable std::mutex mutex_;                   // guards what follows
  drivers::DeviceState state_ = drivers::DeviceState::not_started;
  std::string detail_;
  drivers::gas::GasCounters counters_;
  std::deque<signal::BreathRecord> recent_;
  std::jthread thread_;                        // last: starts after everything above exists
};

}  // namespace physiod::daemon
