// Kernel-regularised FIR identification of one input -> output response at a 1-s grid
// (METHOD.md section 2; seed chapters 4 to 6): options in, a FirModel value out.
// Offsets: subtract the pre-exercise baseline (mean of the first K samples of input and
// output, the seed's K = 150), or estimate an unregularised constant term (projected out
// of the regression, so the marginal likelihood is the restricted one, N -> N - 1).
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "model/identification/kernel.h"
#include "model/identification/marginal_likelihood.h"
#include "model/identification/regression.h"
#include "model/identification/tuning.h"

namespace physiod::identification {

enum class OffsetMode { baseline, constant };
std::string_view to_string(OffsetMode m);

struct FirOptions {
  KernelKind kernel = KernelKind::ss;
  bool auto_kernel = false;          // try every kernel, keep the best marginal likelihood
  int order = 400;                   // n; capped at N - kMinResidualSamples with a note
  TuneOptions tune;
  // Fixed / grid tuning values and the starting point of the others. Defaults: the seed's
  // treadmill values (SS, c = 1, lambda = 0.987, gamma = sigma^2 = 200).
  KernelParams kernel_params{1.0, 0.987, 0.0};
  std::optional<double> sigma2;      // fixed noise variance; default: least squares (fixed: 200)
  OffsetMode offset = OffsetMode::baseline;
  int baseline_samples = 150;
  Prewindow prewindow = Prewindow::hold;
  double sample_time_s = 1.0;
};

// Fewer residual samples than this make the least-squares noise variance meaningless.
inline constexpr int kMinResidualSamples = 50;

enum class FitStatus { ok, warning, failed };
std::string_view to_string(FitStatus s);

// One kernel's tuned result, kept for `auto` (the comparison across kernels).
struct KernelCandidate {
  KernelKind kernel;
  Hyper hyper;
  double neg2_log_marglik;
};

struct FirModel {
  FitStatus status = FitStatus::failed;
  std::string message;               // why failed, or notes (order capped, jitter used, ...)

  KernelKind kernel = KernelKind::ss;
  Tuning tuning = Tuning::ml;
  NoiseMode noise = NoiseMode::least_squares;
  bool sigma2_fixed_by_user = false;
  Hyper hyper;                       // kernel hyperparameters and sigma^2
  int order = 0;
  double sample_time_s = 1.0;
  OffsetMode offset = OffsetMode::baseline;
  Prewindow prewindow = Prewindow::hold;
  int baseline_samples = 0;
  double baseline_input = 0.0;       // subtracted from u before the regressor
  double baseline_output = 0.0;      // added to the FIR output (the constant term in constant mode)
  // The input map (live.h, Input map): an input away from the baseline's level enters the
  // FIR as u - baseline_input - input_offset (fir_input()); 0: linear, as fit_fir makes.
  double input_offset = 0.0;

  Eigen::VectorXd impulse_response;     // g(1..n), output units per input unit per sample
  Eigen::VectorXd impulse_response_sd;  // posterior standard deviation
  Eigen::VectorXd step_response;        // cumulative sum of g
  double gain = 0.0;                    // sum of g
  double time_index_s = 0.0;            // first time the step response reaches 75 % of its extreme
  double fit = 0.0;                     // seed eq. 4.12 on the estimation data
  double noise_variance = 0.0;
  double neg2_log_marglik = 0.0;
  double dof = 0.0;                     // effective number of parameters
  double criterion = 0.0;               // what the tuning minimised
  int n_samples = 0;
  int evaluations = 0;
  FactorStatus factor = FactorStatus::cholesky;
  std::vector<KernelCandidate> candidates;  // auto: every kernel tried
};

FirModel fit_fir(const Eigen::VectorXd& u, const Eigen::VectorXd& y, const FirOptions& options);

// Inputs within this of the baseline input are at the baseline's level (input units; the
// phase codes are whole numbers, so any tolerance far below 1 tells them apart).
inline constexpr double kBaselineLevelTolerance = 1e-9;

// What the FIR sees for the input deviation v = u - baseline_input: v at the baseline's
// level, v - input_offset away from it (a one-parameter static map before the FIR).
inline double fir_input(double v, double input_offset) {
  return std::abs(v) > kBaselineLevelTolerance ? v - input_offset : v;
}

// The model's output for input u (same units, baseline handling and input map as the
// estimation).
Eigen::VectorXd predict(const FirModel& m, const Eigen::VectorXd& u);

// Seed eq. 4.12: 1 - |y_hat - y| / |y - mean(y)|.
double fit_ratio(const Eigen::VectorXd& y_hat, const Eigen::VectorXd& y);

// The model of the output y * factor (factor > 0, e.g. 1 / body mass for a per-kg
// channel): the estimator is linear in y, so g, its sd, the step response, the gain and
// the output baseline scale by factor, sigma^2 and the kernel's scale c by factor^2, and
// -2 log p(y) by the change of variables, + 2 N ln(factor); lambda, rho, the fit, the
// dof and the time index are unchanged.
FirModel scaled_output(FirModel m, double factor);

// Step-response figures from an impulse response (sample time ts).
double time_index(const Eigen::VectorXd& step_response, double ts);

}  // namespace physiod::identification
