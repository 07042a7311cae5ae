// CPU cost of the ICM-20948 driver (drivers/imu/icm20948/icm20948.h) per sample, against
// the register-level device model on the simulated bus, in simulated time (no sleeping:
// one iteration is one sample period of chip time):
//   BM_ImuModelOnly/0        the model alone, direct-mode configuration (102.27 Hz):
//                            advance_to() one sample period, its INT edge collected.
//   BM_ImuModelOnly/1        the same at 1125 Hz with the FIFO on; every 11 samples the
//                            FIFO is reset by a bus write (standing in for the driver's
//                            drain, so the model keeps writing frames as it would).
//   BM_ImuDriverAndModel/0   model + driver: poll() and on_data_ready() each sample, one
//                            23-byte burst per sample (ACCEL_XOUT_H..EXT_SLV_SENS_DATA_08).
//   BM_ImuDriverAndModel/1   model + driver in FIFO mode: FIFO_COUNT and ~11 frames of 23
//                            bytes per read, timestamps back-computed.
// items/s = samples per second of CPU; the driver's own share per sample is
// DriverAndModel - ModelOnly (the simulated bus's transfer routing and the model's
// register handling are in ModelOnly only in part: what the driver's transfers cost the
// model is counted on the driver's side, as the bus would cost it on the gateway).
// Counters: transfers and payload bytes per sample.
// Run: build/release/bench/physiod_bench --benchmark_filter=Imu --benchmark_repetitions=5
//      --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cstdint>
#include <vector>

#include "drivers/gpio/data_ready_line.h"
#include "drivers/i2c/simulated_bus.h"
#include "drivers/imu/icm20948/icm20948.h"
#include "drivers/imu/icm20948/icm20948_model.h"
#include "drivers/imu/motion.h"

namespace {

using namespace physiod::drivers;
using imu::Icm20948;

constexpr std::int64_t kMs = 1'000'000;

double rate_of(const benchmark::State& state) { return state.range(0) == 0 ? 100.0 : 1125.0; }

// Model, bus and driver, brought to streaming in simulated time.
struct Bench {
  explicit Bench(double rate_hz) : model(imu::slow_tumble(0.5)), driver(bus, config(rate_hz)) {
    bus.attach(imu::kIcm20948AddressAd0Low, model);
    model.set_data_ready_callback([this](std::int64_t t) { edges.push_back({t}); });
    while (driver.state() != Icm20948::State::streaming && now < 2'000 * kMs) {
      now += kMs;
      model.advance_to(now);
      driver.poll(now);
      edges.clear();
    }
    period_ns = 1e9 / driver.odr_hz();
  }
  static imu::Icm20948Config config(double rate_hz) {
    imu::Icm20948Config c;
    c.rate_hz = rate_hz;
    return c;
  }
  // One sample period later (accumulated in double: the chip's period is not whole ns).
  std::int64_t next_time() {
    ++k;
    return start + static_cast<std::int64_t>(static_cast<double>(k) * period_ns);
  }

  imu::Icm20948Model model;
  i2c::SimulatedBus bus;
  Icm20948 driver;
  std::vector<gpio::Edge> edges;
  std::int64_t now = 0;
  std::int64_t start = 0;
  double period_ns = 0;
  std::int64_t k = 0;
};

void BM_ImuModelOnly(benchmark::State& state) {
  Bench b(rate_of(state));
  if (b.driver.state() != Icm20948::State::streaming) {
    state.SkipWithError("the driver did not stream");
    return;
  }
  b.start = b.now;
  const std::uint8_t fifo_reset[] = {0x68, 0x1F}, fifo_release[] = {0x68, 0x00};  // FIFO_RST (bank 0)
  const bool fifo = b.driver.fifo_mode();
  const std::uint64_t samples0 = b.model.counters().samples;
  std::uint64_t n = 0;
  for (auto _ : state) {
    b.model.advance_to(b.next_time());
    b.edges.clear();
    if (fifo && ++n % 11 == 0) {
      b.bus.write(imu::kIcm20948AddressAd0Low, fifo_reset);
      b.bus.write(imu::kIcm20948AddressAd0Low, fifo_release);
    }
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(b.model.counters().samples - samples0));
  state.SetLabel(fifo ? "1125 Hz, FIFO" : "102.27 Hz, direct");
}

void BM_ImuDriverAndModel(benchmark::State& state) {
  Bench b(rate_of(state));
  if (b.driver.state() != Icm20948::State::streaming) {
    state.SkipWithError("the driver did not stream");
    return;
  }
  b.start = b.now;
  const std::uint64_t samples0 = b.driver.counters().samples;
  const std::uint64_t transfers0 = b.bus.counters().transfers;
  const std::uint64_t bytes0 = b.bus.counters().bytes_read + b.bus.counters().bytes_written;
  std::vector<imu::ImuSample> out;
  out.reserve(64);
  for (auto _ : state) {
    const std::int64_t t = b.next_time();
    b.model.advance_to(t);
    b.driver.poll(t);
    out.clear();
    b.driver.on_data_ready(b.edges, 0, t, out);
    b.edges.clear();
    benchmark::DoNotOptimize(out.data());
  }
  const double samples = static_cast<double>(b.driver.counters().samples - samples0);
  if (b.driver.state() != Icm20948::State::streaming || b.driver.counters().transfer_errors != 0) {
    state.SkipWithError("the stream broke");
    return;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(samples));
  if (samples == 0) return;
  state.counters["transfers_per_sample"] = static_cast<double>(b.bus.counters().transfers - transfers0) / samples;
  state.counters["bytes_per_sample"] =
      static_cast<double>(b.bus.counters().bytes_read + b.bus.counters().bytes_written - bytes0) / samples;
  state.SetLabel(b.driver.fifo_mode() ? "1125 Hz, FIFO" : "102.27 Hz, direct");
}

BENCHMARK(BM_ImuModelOnly)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ImuDriverAndModel)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

}  // namespace
