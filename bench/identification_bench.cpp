// Cost of kernel-regularised FIR identification (model/identification) at the sizes of a
// stair session: n = 400 taps, N = 720 (12 min) and 1200 (20 min) one-second samples;
// plus the growth with n and N. Data: a first-order system (gain 10, T = 20 s) driven by
// stair-like phase levels, 5 dB SNR, seed 1213.
// Run: build/release/bench/physiod_bench --benchmark_filter=Fir --benchmark_repetitions=5
#include <benchmark/benchmark.h>

#include <random>

#include "model/identification/fir.h"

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
  const Eigen::MatrixXd P = kernel_matrix(KernelKind::ss, {1.0, 0.987, 0}, n);
  for (auto _ : state) {
    const QrData q = compress(fir_regressor(d.u, n, Prewindow::hold), d.y, N);
    benchmark::DoNotOptimize(evaluate(q, P, 200.0).theta.data());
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

}  // namespace
