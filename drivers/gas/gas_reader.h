// The gas analyser device: a serial port, a protocol, and the reconnect state machine.
//
//   not_started --poll--> connecting --open ok--> streaming --EOF/EIO/ENODEV--> reconnecting
//                             |                                                   |
//                             +--open failed--> reconnecting --retry due--> connecting
//
// Retries back off: the first after first_retry (0.5 s, so a replugged adapter is back
// within 1 s), doubling up to max_retry (5 s). The port is owned here and closed on loss;
// the protocol keeps its header across a reconnect (the same analyser) but drops a
// partial line. Single-threaded: poll() is the only entry point that does I/O; the
// daemon runs it on the gas thread, `physio gas-read` in its main loop.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "drivers/device_state.h"
#include "drivers/gas/protocol.h"
#include "drivers/monotonic_clock.h"
#include "drivers/serial/serial_port.h"

namespace physiod::drivers::gas {

struct GasReaderOptions {
  serial::PortOptions port;
  std::string protocol = "breath-csv";
  ProtocolOptions protocol_options;
  std::chrono::milliseconds first_retry{500};
  std::chrono::milliseconds max_retry{5000};
  MonotonicClock clock;  // a breath's receive time (accelerated only for a simulated analyser)
};

struct GasCounters {
  ProtocolCounters protocol;       // bytes, breaths, dropped lines, bytes discarded, ...
  std::uint64_t reconnects = 0;    // successful opens after the first
  std::uint64_t open_failures = 0;
  std::string last_error;
};

struct GasEvent {
  enum class Kind {
    breath,   // `breath`
    state,    // the device state changed to `state`; `message` says why
    header,   // the protocol understood a header (`message`)
    dropped,  // a line was dropped (`message`)
    warning,  // e.g. garbage on the line: check the baud rate
  };
  Kind kind = Kind::breath;
  signal::BreathRecord breath;
  DeviceState state = DeviceState::not_started;
  std::string message;
};

using PortOpener = std::function<serial::PortOpened(const serial::PortOptions&)>;

struct GasReaderCreated;

class GasReader {
 public:
  // Refuses an unknown protocol or a bad column map (no object then).
  static GasReaderCreated create(const GasReaderOptions& options, PortOpener opener);

  // Waits at most max_wait for bytes (or until a retry is due), handles them and returns
  // the events, in order. Never throws; a lost device is a state event.
  std::vector<GasEvent> poll(std::chrono::milliseconds max_wait);

  DeviceState state() const { return state_; }
  const std::string& detail() const { return detail_; }
  GasCounters counters() const;
  const GasReaderOptions& options() const { return options_; }

 private:
  GasReader(const GasReaderOptions& options, PortOpener opener, std::unique_ptr<Protocol> protocol);
  void set_state(DeviceState s, std::string why, std::vector<GasEvent>& out);
  void try_open(std::vector<GasEvent>& out);
  void lose(std::string why, std::vector<GasEvent>& out);
  void read_available(std::vector<GasEvent>& out);

  GasReaderOptions options_;
  PortOpener opener_;
  std::unique_ptr<Protocol> protocol_;
  std::unique_ptr<serial::Port> port_;
  DeviceState state_ = DeviceState::not_started;
  std::string detail_;
  std::chrono::steady_clock::time_point retry_at_{};
  std::chrono::milliseconds backoff_{0};
  bool opened_once_ = false;
  std::uint64_t reconnects_ = 0, open_failures_ = 0;
  std::string last_error_;
  std::uint64_t garbage_reported_ = 0;
  std::chrono::steady_clock::time_point garbage_report_at_{};
  std::vector<ProtocolEvent> events_;  // reused per read
};

struct GasReaderCreated {
  std::optional<GasReader> reader;
  std::string message;
};

}  // namespace physiod::drivers::gas
