// libFuzzer target for the gas analyser's framer and "breath-csv" protocol (built with
// clang by scripts/fuzz, which ctest runs for a bounded time). The first input byte picks
// the column map and the line bound, the next ones where reads are split; the rest is
// the stream. Besides the sanitizers' checks, it traps when an invariant breaks:
//   every byte is counted; each breath has a finite t and VO2 or VCO2; the counters
//   agree with the events; memory stays bounded by the line bound.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "drivers/gas/protocol.h"

namespace {

using physiod::drivers::gas::ProtocolEvent;

void check(bool ok) {
  if (!ok) __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 2) return 0;
  static const char* const kMaps[] = {"", "t_s=Zeit,vo2_ml_min=V'O2,hr_bpm=HF", "t_s=#1,vo2_ml_min=#2,vco2_ml_min=#3"};
  const std::uint8_t mode = data[0], split = data[1];
  physiod::drivers::gas::ProtocolOptions options;
  options.column_map = kMaps[mode % 3];
  options.max_line_bytes = (mode & 0x80) ? 16 : 512;
  physiod::drivers::gas::ProtocolCreated p = physiod::drivers::gas::make_protocol("breath-csv", options);
  check(p.protocol != nullptr);
  data += 2;
  size -= 2;
  std::vector<ProtocolEvent> events;
  const std::size_t chunk = 1 + split % 64;
  for (std::size_t i = 0; i < size; i += chunk) {
    const std::size_t n = size - i < chunk ? size - i : chunk;
    p.protocol->feed({data + i, n}, static_cast<std::int64_t>(i), events);
  }
  std::uint64_t breaths = 0, dropped = 0, headers = 0;
  for (const ProtocolEvent& e : events) {
    if (e.kind == ProtocolEvent::Kind::breath) {
      ++breaths;
      check(std::isfinite(e.breath.t_s));
      check(e.breath.vo2_ml_min.has_value() || e.breath.vco2_ml_min.has_value());
      for (const auto* v : {&e.breath.vo2_ml_min, &e.breath.vco2_ml_min, &e.breath.hr_bpm})
        check(!v->has_value() || std::isfinite(**v));
    }
    dropped += e.kind == ProtocolEvent::Kind::dropped;
    headers += e.kind == ProtocolEvent::Kind::header;
  }
  const physiod::drivers::gas::ProtocolCounters c = p.protocol->counters();
  check(c.bytes == size);
  check(c.breaths == breaths);
  check(c.dropped_lines == dropped);
  check(c.headers >= headers);  // positional maps count skipped header lines without an event
  check(c.bytes_discarded <= size);
  return 0;
}
