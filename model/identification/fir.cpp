// fit_fir: validation, offsets, regression, tuning, and the figures of the model.
#include "model/identification/fir.h"

#include <cmath>

namespace physiod::identification {

std::string_view to_string(OffsetMode m) { return m == OffsetMode::constant ? "constant" : "baseline"; }

std::string_view to_string(FitStatus s) {
  switch (s) {
    case FitStatus::ok: return "ok";
    case FitStatus::warning: return "warning";
    case FitStatus::failed: return "failed";
  }
  return "?";
}

double fit_ratio(const Eigen::VectorXd& y_hat, const Eigen::VectorXd& y) {
  const double spread = (y.array() - y.mean()).matrix().norm();
  return 1.0 - (y_hat - y).norm() / spread;
}

double time_index(const Eigen::VectorXd& step, double ts) {
  if (step.size() == 0) return 0.0;
  Eigen::Index at = 0;
  step.cwiseAbs().maxCoeff(&at);
  const double target = 0.75 * step(at);
  for (Eigen::Index k = 0; k < step.size(); ++k) {
    if ((target >= 0 && step(k) >= target) || (target < 0 && step(k) <= target))
      return static_cast<double>(k + 1) * ts;
  }
  return static_cast<double>(at + 1) * ts;
}

namespace {

FirModel failed(std::string message) {
  FirModel m;
  m.status = FitStatus::failed;
  m.message = std::move(message);
  return m;
}

void note(FirModel& m, const std::string& text) {
  if (m.status == FitStatus::ok) m.status = FitStatus::warning;
  m.message += (m.message.empty() ? "" : "; ") + text;
}

// The seed's fixed gamma (sigma^2) when fixed tuning is asked for without one.
constexpr double kSeedSigma2 = 200.0;

}  // namespace

FirModel fit_fir(const Eigen::VectorXd& u_raw, const Eigen::VectorXd& y_raw, const FirOptions& o) {
  const Eigen::Index N = u_raw.size();
  if (y_raw.size() != N) return failed("input and output differ in length");
  if (!u_raw.allFinite() || !y_raw.allFinite()) return failed("input or output holds NaN or inf");
  if (o.order < 1) return failed("order must be at least 1");
  if (N < kMinResidualSamples + 10)
    return failed("too few samples: " + std::to_string(N) + " (at least " + std::to_string(kMinResidualSamples + 10) +
                  " needed)");
  if (o.baseline_samples < 1 && o.offset == OffsetMode::baseline) return failed("baseline samples must be at least 1");

  FirModel m;
  m.status = FitStatus::ok;
  m.order = std::min<int>(o.order, static_cast<int>(N) - kMinResidualSamples);
  if (m.order < o.order)
    note(m, "order capped at " + std::to_string(m.order) + " (record of " + std::to_string(N) + " samples)");
  m.tuning = o.tune.tuning;
  m.noise = o.tune.noise;
  m.sample_time_s = o.sample_time_s;
  m.offset = o.offset;
  m.prewindow = o.prewindow;
  m.n_samples = static_cast<int>(N);

  // Offsets.
  Eigen::VectorXd u = u_raw, y = y_raw;
  const int n = m.order;
  Eigen::MatrixXd Phi;
  double n_eff = static_cast<double>(N);
  Eigen::RowVectorXd phi_mean;
  if (o.offset == OffsetMode::baseline) {
    const int K = std::min<int>(o.baseline_samples, static_cast<int>(N));
    m.baseline_samples = K;
    m.baseline_input = u.head(K).mean();
    m.baseline_output = y.head(K).mean();
    u.array() -= m.baseline_input;
    y.array() -= m.baseline_output;
    Phi = fir_regressor(u, n, o.prewindow);
  } else {
    // Unregularised constant: project it out (flat prior), which leaves N - 1 samples.
    Phi = fir_regressor(u, n, o.prewindow);
    phi_mean = Phi.colwise().mean();
    const double y_mean = y.mean();
    Phi.rowwise() -= phi_mean;
    y.array() -= y_mean;
    m.baseline_output = y_mean;  // completed below once theta is known
    n_eff -= 1.0;
  }
  if ((Phi.array().abs().colwise().maxCoeff() < 1e-12 * std::max(1.0, u_raw.cwiseAbs().maxCoeff())).all())
    return failed("the input is constant: nothing to identify");

  const QrData d = compress(Phi, y, n_eff);
  const double ls_sigma2 = least_squares_noise_variance(d);
  const bool user_sigma2 = o.sigma2.has_value();
  m.sigma2_fixed_by_user = user_sigma2;
  double sigma2 = user_sigma2 ? *o.sigma2 : (o.tune.tuning == Tuning::fixed ? kSeedSigma2 : ls_sigma2);
  if (!(sigma2 > 0) || !std::isfinite(sigma2)) {
    if (user_sigma2) return failed("sigma2 must be positive");
    // An exact least-squares fit (noise-free data): fall back to a tiny fraction of the output energy.
    sigma2 = std::max(1e-12 * y.squaredNorm() / static_cast<double>(N), 1e-300);
    note(m, "least-squares residual is zero; noise variance floored");
  }

  TuneOptions to = o.tune;
  if (user_sigma2 && to.noise == NoiseMode::joint) {
    to.noise = NoiseMode::least_squares;
    note(m, "sigma2 given: joint noise estimation off");
  }
  m.noise = to.noise;
  const Hyper start{o.kernel_params, sigma2};

  std::vector<KernelKind> kinds{o.kernel};
  if (o.auto_kernel) {
    kinds = {KernelKind::tc, KernelKind::ss, KernelKind::dc, KernelKind::di};
    to.tuning = Tuning::ml;
    m.tuning = Tuning::ml;
  }
  TuneResult best;
  bool have = false;
  for (KernelKind k : kinds) {
    const TuneResult t = tune(d, k, start, to);
    m.evaluations += t.evaluations;
    if (o.auto_kernel) m.candidates.push_back({k, t.hyper, t.criterion});
    if (!have || t.criterion < best.criterion) {
      best = t;
      m.kernel = k;
      have = true;
    }
  }
  if (!std::isfinite(best.criterion)) return failed("tuning failed: " + best.message);
  if (!best.converged) note(m, best.message);
  m.hyper = best.hyper;
  m.criterion = best.criterion;

  const Evaluation e = evaluate(d, m.kernel, m.hyper.kernel, m.hyper.sigma2, {.dof = true, .posterior_sd = true});
  ++m.evaluations;
  m.factor = e.factor;
  if (e.factor != FactorStatus::cholesky) note(m, "Q factored by " + std::string(to_string(e.factor)));
  if (!e.theta.allFinite()) return failed("the estimate is not finite (numerical failure)");

  m.impulse_response = e.theta;
  m.impulse_response_sd = e.theta_sd;
  m.noise_variance = m.hyper.sigma2;
  m.neg2_log_marglik = e.neg2_log_marglik;
  m.dof = e.dof;
  if (o.offset == OffsetMode::constant) {
    // The constant c0 = mean(y) - mean(Phi) theta; predict() adds it to Phi(u) theta.
    m.baseline_output -= phi_mean.dot(e.theta);
    m.baseline_input = 0.0;
  }
  m.step_response.resize(n);
  double acc = 0.0;
  for (int k = 0; k < n; ++k) m.step_response(k) = acc += e.theta(k);
  m.gain = acc;
  m.time_index_s = time_index(m.step_response, m.sample_time_s);
  // The estimation-data prediction from the regressor already built (predict() rebuilds it).
  const double level = o.offset == OffsetMode::baseline ? m.baseline_output : y_raw.mean();
  m.fit = fit_ratio((Phi * e.theta).array() + level, y_raw);
  return m;
}

Eigen::VectorXd predict(const FirModel& m, const Eigen::VectorXd& u) {
  Eigen::VectorXd v = u.array() - m.baseline_input;
  for (double& x : v) x = fir_input(x, m.input_offset);
  const Eigen::MatrixXd Phi = fir_regressor(v, m.order, m.prewindow);
  return (Phi * m.impulse_response).array() + m.baseline_output;
}

FirModel scaled_output(FirModel m, double factor) {
  const double f2 = factor * factor;
  m.impulse_response *= factor;
  m.impulse_response_sd *= factor;
  m.step_response *= factor;
  m.gain *= factor;
  m.baseline_output *= factor;
  m.noise_variance *= f2;
  m.hyper.sigma2 *= f2;
  m.hyper.kernel.c *= f2;
  const double shift = 2.0 * static_cast<double>(m.n_samples) * std::log(factor);
  m.neg2_log_marglik += shift;
  if (m.tuning == Tuning::ml) m.criterion += shift;
  return m;
}

}  // namespace physiod::identification
