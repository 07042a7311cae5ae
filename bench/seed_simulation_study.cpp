// The seed's simulation study (seed 4.2.2 and 4.3.1), repeated: a first-order system
// K / (T s + 1) with K ~ U(5, 15), T ~ U(15, 25) s, a unit step input, 1 dB SNR, 1-s
// sampling, 20 runs; FIR order 400 with the SS, DC and DI kernels, at the seed's fixed
// hyperparameters and tuned by marginal likelihood. The seed reports average fits of
// 0.9395 (SS), 0.9439 (DC), 0.9547 (DI) at its fixed values.
//
// Our set-up where the seed is silent: N = 600 samples, the step at t = 100 s (the first
// 100 samples are the rest baseline), the input before the record held at rest; the fit
// ratio (seed eq. 4.12) of the model's output against the noise-free output (against the
// noisy output no model can exceed about 0.33 at 1 dB). Random numbers: std::mt19937
// seeded with 2013 (K, T and noise drawn in that order per run).
// Run: build/release/bench/physiod_seed_study [runs]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

#include "model/identification/fir.h"

namespace {

using namespace physiod::identification;

struct Run {
  Eigen::VectorXd u, y, y_clean;
};

Run simulate(std::mt19937& rng) {
  constexpr int kN = 600, kStep = 100;
  std::uniform_real_distribution<double> gain(5.0, 15.0), tau(15.0, 25.0);
  const double K = gain(rng), T = tau(rng);
  Run r{Eigen::VectorXd::Zero(kN), Eigen::VectorXd::Zero(kN), Eigen::VectorXd::Zero(kN)};
  for (int t = kStep; t < kN; ++t) r.u(t) = 1.0;
  // Exact discretisation of K / (T s + 1) under a zero-order hold, one-sample delay.
  const double a = std::exp(-1.0 / T);
  double x = 0.0;
  for (int t = 0; t < kN; ++t) {
    r.y_clean(t) = x;
    x = a * x + K * (1.0 - a) * r.u(t);
  }
  const double var = (r.y_clean.array() - r.y_clean.mean()).square().mean();
  std::normal_distribution<double> e(0.0, std::sqrt(var / std::pow(10.0, 0.1)));  // 1 dB
  r.y = r.y_clean;
  for (int t = 0; t < kN; ++t) r.y(t) += e(rng);
  return r;
}

struct Setting {
  const char* name;
  KernelKind kernel;
  Tuning tuning;
  KernelParams params;
};

}  // namespace

int main(int argc, char** argv) {
  const int runs = argc > 1 ? std::atoi(argv[1]) : 20;
  std::mt19937 rng(2013);
  std::vector<Run> data;
  for (int i = 0; i < runs; ++i) data.push_back(simulate(rng));

  const Setting settings[] = {
      {"SS fixed (c=1, lambda=0.987, gamma=4)", KernelKind::ss, Tuning::fixed, {1.0, 0.987, 0.0}},
      {"DC fixed (c=0.3, lambda=0.999, rho=0.999, gamma=4)", KernelKind::dc, Tuning::fixed, {0.3, 0.999, 0.999}},
      {"DI fixed (c=0.3, lambda=0.95, gamma=4)", KernelKind::di, Tuning::fixed, {0.3, 0.95, 0.0}},
      {"SS marginal likelihood", KernelKind::ss, Tuning::ml, {1.0, 0.987, 0.0}},
      {"DC marginal likelihood", KernelKind::dc, Tuning::ml, {0.3, 0.99, 0.9}},
      {"DI marginal likelihood", KernelKind::di, Tuning::ml, {0.3, 0.95, 0.0}},
      {"TC marginal likelihood", KernelKind::tc, Tuning::ml, {1.0, 0.95, 0.0}},
  };
  std::printf("| setting | mean fit | min | max | mean gain error %% |\n|---|---|---|---|---|\n");
  for (const Setting& s : settings) {
    double sum = 0, lo = 1e9, hi = -1e9, gain_err = 0;
    for (int i = 0; i < runs; ++i) {
      FirOptions o;
      o.kernel = s.kernel;
      o.order = 400;
      o.tune.tuning = s.tuning;
      o.kernel_params = s.params;
      o.baseline_samples = 100;
      if (s.tuning == Tuning::fixed) o.sigma2 = 4.0;
      const FirModel m = fit_fir(data[i].u, data[i].y, o);
      if (m.status == FitStatus::failed) {
        std::fprintf(stderr, "%s run %d failed: %s\n", s.name, i, m.message.c_str());
        return 1;
      }
      const double f = fit_ratio(predict(m, data[i].u), data[i].y_clean);
      const double true_gain = data[i].y_clean.tail(50).mean();
      sum += f, lo = std::min(lo, f), hi = std::max(hi, f);
      gain_err += std::abs(m.gain - true_gain) / true_gain * 100.0;
    }
    std::printf("| %s | %.4f | %.4f | %.4f | %.1f |\n", s.name, sum / runs, lo, hi, gain_err / runs);
  }
  return 0;
}
