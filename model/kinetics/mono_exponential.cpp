// Mono-exponential kinetics with a time delay (seed eq. 2.1): evaluation, gradient, the
// Levenberg-Marquardt fit with linearised intervals, and the constant baseline fit.
#include "model/kinetics/mono_exponential.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "model/kinetics/student_t.h"
#include "model/text/number_format.h"

namespace physiod::kinetics {
namespace {

constexpr int kParameters = 3;
// Singular values below this fraction of the largest make (J^T J)^-1 meaningless.
constexpr double kRankTolerance = 1e-10;

ParameterEstimate with_interval(double estimate, double se, double t_quantile) {
  return {estimate, se, estimate - t_quantile * se, estimate + t_quantile * se};
}

bool all_finite(const std::vector<double>& v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

MonoExponentialFit fit_fail(FitStatus s, std::string message) {
  MonoExponentialFit f;
  f.status = s;
  f.message = std::move(message);
  return f;
}

}  // namespace

std::string_view to_string(FitStatus s) {
  switch (s) {
    case FitStatus::ok: return "ok";
    case FitStatus::bad_input: return "bad input";
    case FitStatus::too_few_points: return "too few points";
    case FitStatus::not_converged: return "not converged";
    case FitStatus::singular: return "singular";
  }
  return "unknown";
}

double MonoExponential::at(double t_s) const {
  if (hold_before_delay && t_s < td_s) return baseline;
  return baseline + amplitude * (1.0 - std::exp(-(t_s - td_s) / tau_s));
}

Eigen::Vector3d MonoExponential::gradient(double t_s) const {
  if (hold_before_delay && t_s < td_s) return Eigen::Vector3d::Zero();
  const double e = std::exp(-(t_s - td_s) / tau_s);
  return {1.0 - e, -amplitude * e / tau_s, -amplitude * e * (t_s - td_s) / (tau_s * tau_s)};
}

double MonoExponentialFit::prediction_half_width(double t_s) const {
  const Eigen::Vector3d g = curve.gradient(t_s);
  return t_quantile * std::sqrt(g.dot(covariance * g) + residual_sd * residual_sd);
}

MonoExponentialFit fit_mono_exponential(const std::vector<double>& t_s, const std::vector<double>& y,
                                        const MonoExponentialOptions& o) {
  if (t_s.size() != y.size()) return fit_fail(FitStatus::bad_input, "times and values differ in length");
  if (!all_finite(t_s) || !all_finite(y) || !std::isfinite(o.baseline))
    return fit_fail(FitStatus::bad_input, "a time or value is not finite");
  if (!(o.level > 0.0 && o.level < 1.0)) return fit_fail(FitStatus::bad_input, "the level must be in (0, 1)");
  const int m = static_cast<int>(y.size());
  if (m <= kParameters)
    return fit_fail(FitStatus::too_few_points, std::to_string(m) + " points: fitting amplitude, TD and tau needs at least " +
                                                   std::to_string(kParameters + 1));

  std::vector<MonoExponentialStart> starts = o.starts;
  if (starts.empty()) {
    const std::size_t quarter = std::max<std::size_t>(1, y.size() / 4);
    const double tail = std::accumulate(y.end() - static_cast<std::ptrdiff_t>(quarter), y.end(), 0.0) /
                        static_cast<double>(quarter);
    const double t_first = *std::min_element(t_s.begin(), t_s.end());
    for (const double tau : {10.0, 30.0, 90.0}) starts.push_back({tail - o.baseline, t_first, tau});
  }

  MonoExponential model;
  model.baseline = o.baseline;
  model.hold_before_delay = o.hold_before_delay;
  const numerics::ResidualFunction residuals = [&](const Eigen::VectorXd& x, Eigen::VectorXd& r, Eigen::MatrixXd& j) {
    if (!(x(2) > 0.0)) return false;  // tau > 0: the domain of the model
    MonoExponential c = model;
    c.amplitude = x(0);
    c.td_s = x(1);
    c.tau_s = x(2);
    r.resize(m);
    j.resize(m, kParameters);
    for (int i = 0; i < m; ++i) {
      r(i) = c.at(t_s[static_cast<std::size_t>(i)]) - y[static_cast<std::size_t>(i)];
      j.row(i) = c.gradient(t_s[static_cast<std::size_t>(i)]).transpose();
    }
    return true;
  };

  numerics::LmResult best;
  bool have_best = false;
  std::string last_failure;
  for (const MonoExponentialStart& s : starts) {
    const numerics::LmResult r = numerics::levenberg_marquardt(residuals, Eigen::Vector3d(s.amplitude, s.td_s, s.tau_s), o.lm);
    if (r.status != numerics::LmStatus::converged) {
      last_failure = r.message;
      continue;
    }
    if (!have_best || r.rss < best.rss) {
      best = r;
      have_best = true;
    }
  }
  if (!have_best)
    return fit_fail(FitStatus::not_converged, "Levenberg-Marquardt did not converge from any of " +
                                                  std::to_string(starts.size()) + " starts (" + last_failure + ")");

  MonoExponentialFit f;
  f.curve = model;
  f.curve.amplitude = best.x(0);
  f.curve.td_s = best.x(1);
  f.curve.tau_s = best.x(2);
  f.rss = best.rss;
  f.n_points = m;
  f.df = m - kParameters;
  f.iterations = best.iterations;
  f.residual_sd = std::sqrt(f.rss / f.df);
  f.t_quantile = *student_t_quantile(0.5 + 0.5 * o.level, f.df);
  f.fitted.resize(y.size());
  for (std::size_t i = 0; i < y.size(); ++i) f.fitted[i] = f.curve.at(t_s[i]);

  // (J^T J)^-1 = V S^-2 V^T from the SVD of J, which also tells a rank-deficient J apart.
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(best.jacobian, Eigen::ComputeThinV);
  const Eigen::VectorXd sv = svd.singularValues();
  if (!(sv(0) > 0.0) || sv(kParameters - 1) <= kRankTolerance * sv(0))
    return fit_fail(FitStatus::singular, "the Jacobian is rank deficient at the solution (amplitude " +
                                             text::significant(f.curve.amplitude) +
                                             "): amplitude, TD and tau cannot be told apart from these data (is there a response?)");
  const Eigen::MatrixXd v = svd.matrixV();
  f.covariance = f.residual_sd * f.residual_sd * v * sv.cwiseInverse().cwiseAbs2().asDiagonal() * v.transpose();
  f.amplitude = with_interval(f.curve.amplitude, std::sqrt(f.covariance(0, 0)), f.t_quantile);
  f.td_s = with_interval(f.curve.td_s, std::sqrt(f.covariance(1, 1)), f.t_quantile);
  f.tau_s = with_interval(f.curve.tau_s, std::sqrt(f.covariance(2, 2)), f.t_quantile);
  f.status = FitStatus::ok;
  return f;
}

ConstantFit fit_constant(const std::vector<double>& y, double level) {
  ConstantFit f;
  if (!all_finite(y) || !(level > 0.0 && level < 1.0)) {
    f.message = !all_finite(y) ? "a value is not finite" : "the level must be in (0, 1)";
    return f;
  }
  f.n_points = static_cast<int>(y.size());
  if (f.n_points < 2) {
    f.status = FitStatus::too_few_points;
    f.message = std::to_string(f.n_points) + " points: a mean with a standard error needs at least 2";
    return f;
  }
  f.df = f.n_points - 1;
  const double n = static_cast<double>(f.n_points);
  const double mean = std::accumulate(y.begin(), y.end(), 0.0) / n;
  double ss = 0.0;
  for (double v : y) ss += (v - mean) * (v - mean);
  f.residual_sd = std::sqrt(ss / f.df);
  const double tq = *student_t_quantile(0.5 + 0.5 * level, f.df);
  f.mean = with_interval(mean, f.residual_sd / std::sqrt(n), tq);
  f.prediction_half_width = tq * f.residual_sd * std::sqrt(1.0 + 1.0 / n);
  f.status = FitStatus::ok;
  return f;
}

}  // namespace physiod::kinetics
