// The gas analyser inside physiod: runs the reader (drivers/gas/gas_reader.h) on its own
// thread, and in --simulate mode the simulated analyser (simulated_analyser.h) on a pty
// next to it, so that simulated breaths travel through the real termios driver. Logs
// state changes and warnings, keeps the device status for the health endpoint, and hands
// every breath and state change to the session pipeline (session/session_pipeline.h). An exception in the thread is caught at its boundary (device_thread.h): logged,
// counted, and the loop started again. Stops within one poll interval (20 ms) of
// destruction.
#pragma once

#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "api/fault_counters.h"
#include "daemon/log.h"
#include "daemon/session/input_queue.h"
#include "daemon/simulated_analyser.h"
#include "drivers/device_state.h"
#include "drivers/gas/gas_reader.h"

namespace physiod::daemon {

struct GasServiceCreated;

class GasService {
 public:
  // Refuses a reader that cannot be configured (unknown protocol, bad column map) or a
  // simulator that cannot open its pty; the message names the configuration key.
  // `pipeline` (may be null) gets every breath and state change.
  static std::unique_ptr<GasService> create(drivers::gas::GasReaderOptions options,
                                            std::optional<SimulatedAnalyserOptions> simulator, Logger& log,
                                            api::FaultCounters& faults, session::InputQueue* pipeline,
                                            std::string& error);
  ~GasService();
  GasService(const GasService&) = delete;
  GasService& operator=(const GasService&) = delete;

  drivers::DeviceStatus status() const;

 private:
  GasService(drivers::gas::GasReader reader, std::optional<SimulatedAnalyser> simulator, Logger& log,
             api::FaultCounters& faults, session::InputQueue* pipeline);
  void run(std::stop_token stop);
  void poll_once();

  Logger& log_;
  api::FaultCounters& faults_;
  session::InputQueue* const pipeline_;
  drivers::gas::GasReader reader_;             // the thread's only
  std::optional<SimulatedAnalyser> simulator_; // the thread's only
  const bool simulated_;
  mutable std::mutex mutex_;                   // guards what follows
  drivers::DeviceState state_ = drivers::DeviceState::not_started;
  std::string detail_;
  drivers::gas::GasCounters counters_;
  std::jthread thread_;                        // last: starts after everything above exists
};

}  // namespace physiod::daemon
