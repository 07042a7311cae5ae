// The classical gas-exchange kinetics model (seed eq. 2.1; METHOD.md section 2,
// comparators): a mono-exponential with a time delay,
//   y(t) = baseline + A (1 - exp(-(t - TD) / tau))   for t >= TD,   y(t) = baseline before,
// fitted by Levenberg-Marquardt with the baseline held fixed (as whippr does: the
// baseline is the mean of a window before the step, estimated separately). An on-
// transition has A > 0, an off-transition A < 0. Times in seconds (relative to the step
// when the caller says so), y in the channel's units (ml/min for VO2).
// Uncertainty: cov = s^2 (J^T J)^-1 with s^2 = RSS / (m - p), intervals estimate +- SE *
// t(1 - alpha/2, m - p) (the asymptotic, linearised intervals that R's nls / nlstools
// confint2 report); prediction band at t: fitted +- t(1 - alpha/2, m - p) sqrt(g^T cov g + s^2)
// with g the model's gradient in the parameters at t.
#pragma once

#include <Eigen/Dense>
#include <string>
#include <vector>

#include "model/numerics/levenberg_marquardt.h"

namespace physiod::kinetics {

struct MonoExponential {
  double baseline = 0.0;
  double amplitude = 0.0;
  double td_s = 0.0;
  double tau_s = 1.0;
  // true: the piecewise form of eq. 2.1 (baseline until TD). false: the exponential
  // continued before TD, as whippr's formula reads (it then dips below the baseline).
  bool hold_before_delay = true;

  double at(double t_s) const;
  // d y(t) / d (amplitude, td_s, tau_s): the Jacobian row of the fit.
  Eigen::Vector3d gradient(double t_s) const;
};

// An estimate with its standard error and a two-sided interval at the fit's level.
struct ParameterEstimate {
  double estimate = 0.0;
  double se = 0.0;
  double lower = 0.0;
  double upper = 0.0;
};

enum class FitStatus {
  ok,
  bad_input,      // sizes differ, non-finite values, bad options
  too_few_points, // no residual degrees of freedom
  not_converged,  // Levenberg-Marquardt did not converge (from any start)
  singular,       // J^T J not invertible: the parameters cannot be told apart
};
std::string_view to_string(FitStatus s);

struct MonoExponentialStart {
  double amplitude = 0.0;
  double td_s = 0.0;
  double tau_s = 30.0;
};

struct MonoExponentialOptions {
  double baseline = 0.0;         // held fixed
  bool hold_before_delay = true;
  double level = 0.95;           // of the intervals
  // Starting points of Levenberg-Marquardt; the fit with the smallest RSS among those that
  // converge is kept. Empty: amplitude = mean of the last quarter of the points minus the
  // baseline, TD = the first time, tau = 10, 30 and 90 s.
  std::vector<MonoExponentialStart> starts;
  numerics::LmOptions lm;
};

struct MonoExponentialFit {
  FitStatus status = FitStatus::bad_input;
  std::string message;
  MonoExponential curve;
  ParameterEstimate amplitude, td_s, tau_s;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // of (amplitude, td_s, tau_s)
  double rss = 0.0;
  double residual_sd = 0.0;      // s = sqrt(RSS / df)
  int n_points = 0;
  int df = 0;                    // m - 3
  double t_quantile = 0.0;       // t(1 - alpha/2, df)
  int iterations = 0;            // of the kept start
  std::vector<double> fitted;    // the curve at the data times

  // Half-width of the prediction band at t (the interval a new observation falls in with
  // probability `level`).
  double prediction_half_width(double t_s) const;
};

MonoExponentialFit fit_mono_exponential(const std::vector<double>& t_s, const std::vector<double>& y,
                                        const MonoExponentialOptions& options);

// The baseline as a constant model (a linear model with the slope set to 0, whippr's
// "linear" baseline): the mean, SE = sd / sqrt(n), interval +- SE * t(1 - alpha/2, n - 1),
// prediction half-width t(1 - alpha/2, n - 1) s sqrt(1 + 1/n).
struct ConstantFit {
  FitStatus status = FitStatus::bad_input;
  std::string message;
  ParameterEstimate mean;
  double residual_sd = 0.0;
  int n_points = 0;
  int df = 0;
  double prediction_half_width = 0.0;
};

ConstantFit fit_constant(const std::vector<double>& y, double level = 0.95);

}  // namespace physiod::kinetics
