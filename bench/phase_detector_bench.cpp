// CPU cost of the stair phase detector (model/phase/phase_detector.h) per sample, the code
// physiod's live phase runs (daemon/imu_service.cpp feeds it every sample): a simulated
// stair session (model/phase/ankle_simulator.h, seed 7, 2 flights of 5 strides up and
// down, standing, landings) is made once, then fed sample by sample in a loop; a fresh
// detector every pass through the session, so the stance, swing and anchor paths are all
// in the figure. items/s = samples per second of CPU.
//   BM_PhaseDetectorFeed/100    at 100 Hz (the daemon's default chip rate)
//   BM_PhaseDetectorFeed/1125   at 1125 Hz (the ICM-20948's top rate)
// The live budget at 1125 Hz is 1 / 1125 s = 889 us per sample for everything the
// daemon does; the detector's share must stay a small part of it.
// Run: build/release/bench/physiod_bench --benchmark_filter=PhaseDetector --benchmark_repetitions=5
//      --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <vector>

#include "model/phase/ankle_simulator.h"
#include "model/phase/phase_detector.h"

namespace {

using namespace physiod::phase;

void BM_PhaseDetectorFeed(benchmark::State& state) {
  AnkleSimulatorOptions o;
  o.seed = 7;
  o.rate_hz = static_cast<double>(state.range(0));
  const SimulatedSession sim = simulate_ankle_session(stair_session_script(2, 5), o);
  if (!sim.ok) {
    state.SkipWithError(sim.message.c_str());
    return;
  }
  PhaseDetectorOptions d;
  d.rate_hz = o.rate_hz;
  auto detector = PhaseDetector::create(d).detector;
  std::size_t i = 0;
  long strides = 0;
  for (auto _ : state) {
    if (i == sim.samples.size()) {
      i = 0;
      detector = PhaseDetector::create(d).detector;
    }
    const FeedResult r = detector->feed(sim.samples[i++]);
    strides += r.stride ? 1 : 0;
    benchmark::DoNotOptimize(r);
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["strides"] = static_cast<double>(strides);
}
BENCHMARK(BM_PhaseDetectorFeed)->Arg(100)->Arg(1125);

}  // namespace
