// Throughput and latency of the gas analyser path (drivers/gas):
//   BM_GasProtocolThroughput  breath-csv framing + parsing, 10-column simulator lines fed
//                             in 4096-byte reads; items/s = breaths per second, one core.
//   BM_GasProtocolOneLine     one ~90-byte line fed as the read that completes it: the
//                             parser's share of the latency from a line's last byte.
//   BM_GasPtyLatency          end to end: a line written to a pty master until GasReader
//                             (termios port, poll, protocol) returns its breath; counters
//                             report the worst iteration (max_us).
// Run: build/release/bench/physiod_bench --benchmark_filter=Gas --benchmark_repetitions=5
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <string>

#include "drivers/gas/breath_text_protocol.h"
#include "drivers/gas/gas_reader.h"
#include "drivers/serial/termios_port.h"

namespace {

using namespace physiod::drivers::gas;

std::string breath_line(int k) {
  physiod::signal::BreathRecord b;
  b.t_s = 2.5 * k;
  b.rf_bpm = 24.0;
  b.vt_l = 1.234;
  b.ve_l_min = 29.616;
  b.vo2_ml_min = 1500.0 + k % 100;
  b.vco2_ml_min = 1300.0 + k % 90;
  b.hr_bpm = 120.0 + k % 30;
  b.feo2_pct = 16.512;
  b.feco2_pct = 3.871;
  b.rer = 0.867;
  return format_breath_line(b) + "\r\n";
}

void BM_GasProtocolThroughput(benchmark::State& state) {
  std::string stream = format_breath_header() + "\r\n";
  const int breaths = 10000;
  for (int k = 0; k < breaths; ++k) stream += breath_line(k);
  const auto* data = reinterpret_cast<const std::uint8_t*>(stream.data());
  std::vector<ProtocolEvent> events;
  for (auto _ : state) {
    ProtocolCreated p = make_protocol("breath-csv", {});
    for (std::size_t i = 0; i < stream.size(); i += 4096) {
      events.clear();
      p.protocol->feed({data + i, std::min<std::size_t>(4096, stream.size() - i)}, 0, events);
      benchmark::DoNotOptimize(events.data());
    }
  }
  state.SetItemsProcessed(state.iterations() * breaths);
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(stream.size()));
}

void BM_GasProtocolOneLine(benchmark::State& state) {
  ProtocolCreated p = make_protocol("breath-csv", {});
  std::vector<ProtocolEvent> events;
  const std::string header = format_breath_header() + "\r\n";
  p.protocol->feed({reinterpret_cast<const std::uint8_t*>(header.data()), header.size()}, 0, events);
  const std::string line = breath_line(7);
  for (auto _ : state) {
    events.clear();
    p.protocol->feed({reinterpret_cast<const std::uint8_t*>(line.data()), line.size()}, 0, events);
    benchmark::DoNotOptimize(events.data());
  }
}

void BM_GasPtyLatency(benchmark::State& state) {
  const int master = posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK);
  char name[128];
  if (master < 0 || grantpt(master) != 0 || unlockpt(master) != 0 || ptsname_r(master, name, sizeof name) != 0) {
    state.SkipWithError("no pty");
    return;
  }
  GasReaderOptions o;
  o.port.path = name;
  GasReaderCreated c = GasReader::create(o, physiod::drivers::serial::open_termios_port);
  GasReader& reader = *c.reader;
  while (reader.state() != physiod::drivers::DeviceState::streaming) reader.poll(std::chrono::milliseconds(10));
  const std::string header = format_breath_header() + "\r\n";
  if (::write(master, header.data(), header.size()) < 0) state.SkipWithError("write");
  reader.poll(std::chrono::milliseconds(100));
  double worst_us = 0.0;
  int k = 0;
  for (auto _ : state) {
    const std::string line = breath_line(k++);
    const auto t0 = std::chrono::steady_clock::now();
    if (::write(master, line.data(), line.size()) != static_cast<ssize_t>(line.size())) state.SkipWithError("write");
    bool got = false;
    while (!got)
      for (const GasEvent& e : reader.poll(std::chrono::milliseconds(100))) got = got || e.kind == GasEvent::Kind::breath;
    worst_us = std::max(worst_us, std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
  }
  state.counters["max_us"] = worst_us;
  ::close(master);
}

BENCHMARK(BM_GasProtocolThroughput)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GasProtocolOneLine)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_GasPtyLatency)->Unit(benchmark::kMicrosecond)->Iterations(2000);

}  // namespace
