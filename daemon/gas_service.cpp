// The gas analyser's thread in physiod (see gas_service.h).
#include "daemon/gas_service.h"

#include "daemon/device_thread.h"
#include "drivers/imu/imu_stream.h"
#include "drivers/serial/termios_port.h"

namespace physiod::daemon {

namespace gas = drivers::gas;

std::unique_ptr<GasService> GasService::create(gas::GasReaderOptions options,
                                               std::optional<SimulatedAnalyserOptions> simulator, Logger& log,
                                               api::FaultCounters& faults, session::InputQueue* pipeline,
                                               std::string& error) {
  std::optional<SimulatedAnalyser> sim = simulator ? SimulatedAnalyser::open(*simulator, error) : std::nullopt;
  if (simulator && !sim) return nullptr;
  if (sim) options.port.path = sim->path();
  gas::GasReaderCreated created = gas::GasReader::create(options, drivers::serial::open_termios_port);
  if (!created.reader) {
    error = created.message;
    return nullptr;
  }
  return std::unique_ptr<GasService>(new GasService(std::move(*created.reader), std::move(sim), log, faults, pipeline));
}

GasService::GasService(gas::GasReader reader, std::optional<SimulatedAnalyser> simulator, Logger& log,
                       api::FaultCounters& faults, session::InputQueue* pipeline)
    : log_(log),
      faults_(faults),
      pipeline_(pipeline),
      reader_(std::move(reader)),
      simulator_(std::move(simulator)),
      simulated_(simulator_.has_value()),
      thread_([this](std::stop_token stop) { run(stop); }) {}

GasService::~GasService() {
  thread_.request_stop();
  if (thread_.joinable()) thread_.join();
}

void GasService::run(std::stop_token stop) {
  run_device_thread(stop, "gas", log_, faults_, [this](std::stop_token s) {
    while (!s.stop_requested()) poll_once();
  });
}

void GasService::poll_once() {
  if (simulator_) simulator_->step();
  std::vector<gas::GasEvent> events = reader_.poll(std::chrono::milliseconds(20));
  for (const gas::GasEvent& e : events) {
    if (pipeline_ && e.kind == gas::GasEvent::Kind::breath) pipeline_->push(session::BreathInput{e.breath});
    if (pipeline_ && e.kind == gas::GasEvent::Kind::state)
      pipeline_->push(session::DeviceStatusInput{"gas", e.state, e.message, reader_.options().clock.now_ns()});
    switch (e.kind) {
      case gas::GasEvent::Kind::state:
        log_.log(e.state == drivers::DeviceState::reconnecting || e.state == drivers::DeviceState::failed
                     ? LogLevel::warning
                     : LogLevel::info,
                 "physiod: gas analyser " + std::string(drivers::to_string(e.state)) + ": " + e.message);
        break;
      case gas::GasEvent::Kind::warning: log_.warning("physiod: gas analyser: " + e.message); break;
      case gas::GasEvent::Kind::header: log_.info("physiod: gas analyser " + e.message); break;
      case gas::GasEvent::Kind::dropped: log_.debug("physiod: gas analyser dropped a line: " + e.message); break;
      case gas::GasEvent::Kind::breath: break;
    }
  }
  std::lock_guard lock(mutex_);
  state_ = reader_.state();
  detail_ = reader_.detail();
  counters_ = reader_.counters();
}

drivers::DeviceStatus GasService::status() const {
  std::lock_guard lock(mutex_);
  const gas::ProtocolCounters& p = counters_.protocol;
  std::string detail = detail_ + "; " + std::to_string(p.breaths) + " breaths, " + std::to_string(p.dropped_lines) +
                       " dropped lines, " + std::to_string(p.garbage_lines) + " garbled lines, " +
                       std::to_string(counters_.reconnects) + " reconnects";
  return {"gas", simulated_ ? drivers::DeviceSource::simulated : drivers::DeviceSource::hardware, state_, detail};
}


}  // namespace physiod::daemon
