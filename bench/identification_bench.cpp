// Cost of kernel-regularised FIR identification (model/identification) at the sizes of a
// stair session: n = 400 taps, N = 720 (12 min) and 1200 (20 min) one-second samples;
// plus the growth with n and N. Data: a first-order system (gain 10, T = 20 s) driven by
// stair-like phase levels, 5 dB SNR, seed 1213.
// Run: build/release/bench/physiod_bench --benchmark_filter=Fir --benchmark_repetitions=5
// (Fir matches the batch and the live benchmarks; LiveFir the live ones alone).
#include <benchmark/benchmark.h>

#include <random>

#include "model/identification/fir.h"
#include "model/identification/live.h"

namespace {

using namespace physiod::identification;

struct Data {
  Eigen::VectorXd u, y;
};

Data make_data(int N) {
  std::mt19937 rng(1213);
  std::uniform_int_distribution<int> level(0, 2), hold(30, 90);
  Data d{Eigen::VectorXd::Zero(N), Eigen::VectorXd::Zero(N)};
  for (int t = 150; t < N;) {
    const int v = level(rng), len = hold(rng);
    for (int k = 0; k < len && t < N; ++k) d.u(t++) = v;
  }
  const double a = std::exp(-1.0 / 20.0);
  double x = 0.0;
  for (int t = 0; t < N; ++t) {
    d.y(t) = x;
    x = a * x + 10.0 * (1 - a) * d.u(t);
  }
  const double var = (d.y.array() - d.y.mean()).square().mean();
  std::normal_distribution<double> e(0.0, std::sqrt(var / std::pow(10.0, 0.5)));
  for (int t = 0; t < N; ++t) d.y(t) += e(rng);
  return d;
}

// One QR of [Phi Y] (O(N n^2)) and one evaluation at fixed hyperparameters (O(n^3)).
void BM_FirFixedSolve(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0)), N = static_cast<int>(state.range(1));
  const Data d = make_data(N);
  for (auto _ : state) {
    const QrData q = compress(fir_regressor(d.u, n, Prewindow::hold), d.y, N);
    benchmark::DoNotOptimize(evaluate(q, KernelKind::ss, {1.0, 0.987, 0}, 200.0).theta.data());
  }
}

// One evaluation of the marginal likelihood and its gradient: the unit of tuning cost.
void BM_FirMlCostGradient(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0)), N = static_cast<int>(state.range(1));
  const Data d = make_data(N);
  const QrData q = compress(fir_regressor(d.u, n, Prewindow::hold), d.y, N);
  const Eigen::VectorXd z = to_z(KernelKind::ss, NoiseMode::least_squares, {{1.0, 0.98, 0}, 1.0});
  for (auto _ : state) benchmark::DoNotOptimize(ml_cost_gradient(q, KernelKind::ss, NoiseMode::least_squares, z, 1.0).cost);
}

// The whole batch fit with marginal-likelihood tuning (multi-start BFGS), as `physio fit` runs it.
void fir_tune(benchmark::State& state, KernelKind kind) {
  const int n = static_cast<int>(state.range(0)), N = static_cast<int>(state.range(1));
  const Data d = make_data(N);
  FirOptions o;
  o.kernel = kind;
  o.order = n;
  int evaluations = 0;
  for (auto _ : state) {
    const FirModel m = fit_fir(d.u, d.y, o);
    evaluations = m.evaluations;
    benchmark::DoNotOptimize(m.gain);
  }
  state.counters["evaluations"] = evaluations;
}
void BM_FirTuneMlTc(benchmark::State& s) { fir_tune(s, KernelKind::tc); }
void BM_FirTuneMlSs(benchmark::State& s) { fir_tune(s, KernelKind::ss); }

void sizes(benchmark::internal::Benchmark* b) {
  b->Args({400, 720})->Args({400, 1200});                                        // the targets
  b->Args({100, 1200})->Args({200, 1200})->Args({800, 1200});                    // growth with n
  b->Args({400, 2400})->Args({400, 4800});                                       // growth with N
  b->Unit(benchmark::kMillisecond);
}

BENCHMARK(BM_FirFixedSolve)->Apply(sizes);
BENCHMARK(BM_FirMlCostGradient)->Apply(sizes);
BENCHMARK(BM_FirTuneMlTc)->Apply(sizes);
BENCHMARK(BM_FirTuneMlSs)->Apply(sizes);


// One live update (model/identification/live.h): the O(n^2) forgetting + Givens row update,
// then, with ml, one warm-started quasi-Newton step of the marginal likelihood (gradient
// plus one trial evaluation). The estimator has already streamed N samples (the session
// so far); window W = 1200 samples (20 min, above 2n), warm-up 600 samples.
void live_update(benchmark::State& state, Tuning tuning) {
  const int n = static_cast<int>(state.range(0)), N = static_cast<int>(state.range(1));
  const Data d = make_data(N + 2000);
  LiveFirOptions o;
  o.order = n;
  o.window_samples = std::max(1200.0, 2.0 * n);
  o.warmup_samples = std::min(600, N - 1);
  o.tune.tuning = tuning;
  LiveFirCreated created = LiveFir::create(o);
  if (!created.estimator) {
    state.SkipWithError(created.message.c_str());
    return;
  }
  LiveFir& live = *created.estimator;
  for (int t = 0; t < N; ++t) live.feed(d.u(t), d.y(t));
  int t = N;
  for (auto _ : state) {
    live.feed(d.u(t), d.y(t));
    if (++t == d.u.size()) t = N;
  }
  state.counters["accepted"] = static_cast<double>(live.counters().steps_accepted) /
                               std::max(1L, live.counters().steps);
}
void BM_LiveFirUpdateMl(benchmark::State& s) { live_update(s, Tuning::ml); }
void BM_LiveFirUpdateFixed(benchmark::State& s) { live_update(s, Tuning::fixed); }

void live_sizes(benchmark::internal::Benchmark* b) {
  b->Args({400, 720})->Args({400, 1200});                    // the targets
  b->Args({100, 1200})->Args({200, 1200})->Args({800, 1700});  // growth with n (N > warm-up)
  b->Unit(benchmark::kMillisecond);
}
BENCHMARK(BM_LiveFirUpdateMl)->Apply(live_sizes);
BENCHMARK(BM_LiveFirUpdateFixed)->Apply(live_sizes);

}  // namespace
