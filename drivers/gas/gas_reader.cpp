// The gas analyser device state machine (see gas_reader.h).
#include "drivers/gas/gas_reader.h"

#include <poll.h>

#include <algorithm>
#include <array>
#include <thread>

namespace physiod::drivers::gas {

namespace {

using Clock = std::chrono::steady_clock;

// Garbage is reported at most this often, so that a wrong baud rate is one line per few
// seconds in the log, not one per read.
constexpr std::chrono::seconds kGarbageReportEvery{5};

}  // namespace

GasReaderCreated GasReader::create(const GasReaderOptions& options, PortOpener opener) {
  if (options.first_retry.count() <= 0 || options.max_retry < options.first_retry)
    return {std::nullopt, "retry intervals must satisfy 0 < first_retry <= max_retry"};
  ProtocolCreated p = make_protocol(options.protocol, options.protocol_options);
  if (!p.protocol) return {std::nullopt, p.message};
  return {GasReader(options, std::move(opener), std::move(p.protocol)), ""};
}

GasReader::GasReader(const GasReaderOptions& options, PortOpener opener, std::unique_ptr<Protocol> protocol)
    : options_(options), opener_(std::move(opener)), protocol_(std::move(protocol)) {}

GasCounters GasReader::counters() const {
  return {protocol_->counters(), reconnects_, open_failures_, last_error_};
}

void GasReader::set_state(DeviceState s, std::string why, std::vector<GasEvent>& out) {
  detail_ = why;
  if (s == state_) return;
  state_ = s;
  GasEvent e;
  e.kind = GasEvent::Kind::state;
  e.state = s;
  e.message = std::move(why);
  out.push_back(std::move(e));
}

void GasReader::try_open(std::vector<GasEvent>& out) {
  if (state_ == DeviceState::not_started) set_state(DeviceState::connecting, "opening " + options_.port.path, out);
  serial::PortOpened opened = opener_(options_.port);
  if (!opened.port) {
    ++open_failures_;
    last_error_ = opened.message;
    backoff_ = backoff_.count() == 0 ? options_.first_retry : std::min(backoff_ * 2, options_.max_retry);
    retry_at_ = Clock::now() + backoff_;
    set_state(DeviceState::reconnecting,
              opened.message + "; retrying in " + std::to_string(backoff_.count()) + " ms", out);
    return;
  }
  port_ = std::move(opened.port);
  protocol_->reset();
  if (opened_once_) ++reconnects_;
  opened_once_ = true;
  backoff_ = std::chrono::milliseconds(0);
  set_state(DeviceState::streaming, port_->path() + " open at " + std::to_string(options_.port.baud) + " baud", out);
}

void GasReader::lose(std::string why, std::vector<GasEvent>& out) {
  port_.reset();
  last_error_ = why;
  backoff_ = options_.first_retry;
  retry_at_ = Clock::now() + backoff_;
  set_state(DeviceState::reconnecting, why + "; retrying in " + std::to_string(backoff_.count()) + " ms", out);
}

void GasReader::read_available(std::vector<GasEvent>& out) {
  std::array<std::uint8_t, 4096> buffer;
  // Bounded: a flood cannot keep poll() from returning.
  for (int reads = 0; reads < 64 && port_; ++reads) {
    const serial::ReadResult r = port_->read(buffer);
    if (r.status == serial::ReadStatus::would_block) break;
    if (r.status == serial::ReadStatus::lost) {
      lose(r.message, out);
      break;
    }
    events_.clear();
    protocol_->feed(std::span<const std::uint8_t>(buffer.data(), r.n), options_.clock.now_ns(), events_);
    for (ProtocolEvent& pe : events_) {
      GasEvent e;
      switch (pe.kind) {
        case ProtocolEvent::Kind::breath: e.kind = GasEvent::Kind::breath; break;
        case ProtocolEvent::Kind::header: e.kind = GasEvent::Kind::header; break;
        case ProtocolEvent::Kind::dropped: e.kind = GasEvent::Kind::dropped; break;
      }
      e.breath = std::move(pe.breath);
      e.state = state_;
      e.message = std::move(pe.message);
      out.push_back(std::move(e));
    }
  }
  const ProtocolCounters c = protocol_->counters();
  if (c.garbage_lines > garbage_reported_ && Clock::now() >= garbage_report_at_) {
    GasEvent e;
    e.kind = GasEvent::Kind::warning;
    e.state = state_;
    e.message = std::to_string(c.garbage_lines - garbage_reported_) + " garbled lines discarded (" +
                std::to_string(c.bytes_discarded) + " bytes in all): line noise, or the baud rate (" +
                std::to_string(options_.port.baud) + ") does not match the analyser's";
    last_error_ = e.message;
    out.push_back(std::move(e));
    garbage_reported_ = c.garbage_lines;
    garbage_report_at_ = Clock::now() + kGarbageReportEvery;
  }
}

std::vector<GasEvent> GasReader::poll(std::chrono::milliseconds max_wait) {
  std::vector<GasEvent> out;
  if (!port_) {
    if (state_ == DeviceState::not_started || Clock::now() >= retry_at_) try_open(out);
    if (!port_) {
      // Sleep until the retry is due or max_wait is over, whichever is first.
      const auto wait = std::min<Clock::duration>(max_wait, std::max<Clock::duration>(retry_at_ - Clock::now(), {}));
      std::this_thread::sleep_for(wait);
      return out;
    }
  }
  pollfd pfd{port_->fd(), POLLIN, 0};
  const int ready = ::poll(&pfd, 1, static_cast<int>(max_wait.count()));
  if (ready > 0) read_available(out);  // POLLHUP/POLLERR too: read() says what happened
  return out;
}

}  // namespace physiod::drivers::gas
