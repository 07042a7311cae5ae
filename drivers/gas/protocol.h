// The analyser protocol interface: bytes from the serial port in, breath records out.
// Pure (no I/O, no clock: the receive time is passed in), so every protocol is tested
// table-driven and fuzzed without a device.
//
// Adding an analyser's protocol is one new file plus one registration line:
//   1. drivers/gas/<name>_protocol.{h,cpp}: a class implementing Protocol (take
//      breath_text_protocol.cpp as the template: a LineFramer for line-based protocols,
//      your own framer for binary ones), and a factory
//        ProtocolCreated make_<name>_protocol(const ProtocolOptions&);
//   2. one row in the table of drivers/gas/protocols.cpp: {"<name>", "summary", factory}.
// `physio gas-read --format <name>` and the daemon's gas.protocol key then accept it.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "model/signal/breath_record.h"

namespace physiod::drivers::gas {

struct ProtocolEvent {
  enum class Kind {
    breath,   // `breath` holds a record (possibly with flags)
    header,   // a (new) header was understood; `message` lists the mapped columns
    dropped,  // a line was dropped; `message` says why
  };
  Kind kind = Kind::breath;
  signal::BreathRecord breath;
  std::string message;
};

struct ProtocolCounters {
  std::uint64_t bytes = 0;
  std::uint64_t breaths = 0;          // records delivered
  std::uint64_t flagged_breaths = 0;  // of which with at least one flag
  std::uint64_t headers = 0;
  std::uint64_t dropped_lines = 0;    // framed lines that gave no record (no header yet, bad field, ...)
  std::uint64_t garbage_lines = 0;    // lines discarded by the framer (control bytes: noise, wrong baud)
  std::uint64_t overlong_lines = 0;
  std::uint64_t bytes_discarded = 0;  // bytes of the framer's discarded lines
};

struct ProtocolOptions {
  // Column map for analysers whose names differ from COSMED's: comma-separated
  // `field=NAME` (a header name) or `field=#N` (1-based position; when t_s and every
  // other mapped field are positional, no header is needed). Fields: t_s, vo2_ml_min,
  // vco2_ml_min, hr_bpm, rf_bpm, vt_l, ve_l_min, feo2_pct, feco2_pct, rer.
  // Example: "t_s=Zeit,vo2_ml_min=V'O2,hr_bpm=HF".
  std::string column_map;
  std::size_t max_line_bytes = 512;
};

class Protocol {
 public:
  virtual ~Protocol() = default;
  virtual std::string_view name() const = 0;
  // The bytes of one read, received at received_ns (host CLOCK_MONOTONIC); appends the
  // events they complete to `out`, in order.
  virtual void feed(std::span<const std::uint8_t> bytes, std::int64_t received_ns, std::vector<ProtocolEvent>& out) = 0;
  // After a reconnect: forget a partial record (the header is kept: the same analyser).
  virtual void reset() = 0;
  virtual ProtocolCounters counters() const = 0;
};

struct ProtocolCreated {
  std::unique_ptr<Protocol> protocol;  // empty when refused
  std::string message;                 // why refused (e.g. a bad column map)
};

struct ProtocolInfo {
  std::string_view name;
  std::string_view summary;
  ProtocolCreated (*make)(const ProtocolOptions&);
};

// The registered protocols (drivers/gas/protocols.cpp), and one by name.
std::span<const ProtocolInfo> protocols();
ProtocolCreated make_protocol(std::string_view name, const ProtocolOptions& options);

}  // namespace physiod::drivers::gas
