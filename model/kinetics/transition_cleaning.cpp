// whippr's prediction-band cleaning of one transition window (see the header).
#include "model/kinetics/transition_cleaning.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

namespace physiod::kinetics {
namespace {

// whippr: the exponential baseline is held at the mean of the phase's first 3 breaths, and
// the transition's baseline is the mean of the last 10 fitted values of the baseline phase.
constexpr std::size_t kExponentialBaselineBreaths = 3;
constexpr std::size_t kTransitionBaselineFitted = 10;

TransitionCleaning cleaning_fail(CleaningFitStatus s, std::string message) {
  TransitionCleaning c;
  c.status = s;
  c.message = std::move(message);
  return c;
}

std::string percent(double level) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g %%", 100.0 * level);
  return buf;
}

// A phase of the window: times relative to the onset, values, and the band found for it.
struct Phase {
  std::vector<double> t_s;
  std::vector<double> value;
  std::vector<double> fitted;
  std::vector<double> half_width;
};

bool fit_exponential_phase(Phase& p, double baseline, const TransitionCleaningOptions& o, MonoExponential& curve,
                           std::string& error) {
  MonoExponentialOptions mo;
  mo.baseline = baseline;
  mo.hold_before_delay = o.hold_before_delay;
  mo.level = o.level;
  const MonoExponentialFit f = fit_mono_exponential(p.t_s, p.value, mo);
  if (f.status != FitStatus::ok) {
    error = f.message;
    return false;
  }
  curve = f.curve;
  p.fitted = f.fitted;
  p.half_width.resize(p.t_s.size());
  for (std::size_t i = 0; i < p.t_s.size(); ++i) p.half_width[i] = f.prediction_half_width(p.t_s[i]);
  return true;
}

bool fit_constant_phase(Phase& p, double level, std::string& error) {
  const ConstantFit f = fit_constant(p.value, level);
  if (f.status != FitStatus::ok) {
    error = f.message;
    return false;
  }
  p.fitted.assign(p.t_s.size(), f.mean.estimate);
  p.half_width.assign(p.t_s.size(), f.prediction_half_width);
  return true;
}

}  // namespace

std::string_view to_string(BaselineModel m) { return m == BaselineModel::constant ? "constant" : "exponential"; }

TransitionCleaning clean_transition(const signal::Series& breaths, const TransitionCleaningOptions& o) {
  if (const signal::Resampled c = signal::check_series(breaths); c.status != signal::ResampleStatus::ok)
    return cleaning_fail(CleaningFitStatus::bad_input, c.message);
  if (!std::isfinite(o.onset_s) || !(o.pre_onset_s > 0.0) || !(o.transition_s > 0.0) || !std::isfinite(o.pre_onset_s) ||
      !std::isfinite(o.transition_s) || !(o.level > 0.0 && o.level < 1.0))
    return cleaning_fail(CleaningFitStatus::bad_input,
                         "the window needs a finite onset, positive lengths and a level in (0, 1)");

  // The window's breaths, split at the onset (a breath at the onset is the baseline's).
  Phase base, trans;
  std::vector<std::size_t> index;  // window breath -> index in `breaths`
  for (std::size_t i = 0; i < breaths.t_s.size(); ++i) {
    const double t = breaths.t_s[i] - o.onset_s;
    if (t < -o.pre_onset_s || t > o.transition_s) continue;
    Phase& p = t <= 0.0 ? base : trans;
    p.t_s.push_back(t);
    p.value.push_back(breaths.value[i]);
    index.push_back(i);
  }

  TransitionCleaning c;
  c.n_baseline = base.t_s.size();
  c.n_transition = trans.t_s.size();
  c.baseline_model = o.baseline_model;
  std::string error;
  if (c.baseline_model == BaselineModel::exponential) {
    MonoExponential recovery;
    const std::size_t k = std::min(kExponentialBaselineBreaths, base.value.size());
    const double start = k == 0 ? 0.0 : std::accumulate(base.value.begin(), base.value.begin() + static_cast<std::ptrdiff_t>(k), 0.0) /
                                            static_cast<double>(k);
    if (!fit_exponential_phase(base, start, o, recovery, error)) {
      c.note = "the exponential fit of the baseline phase failed (" + error + "); a constant was used";
      c.baseline_model = BaselineModel::constant;
    }
  }
  if (c.baseline_model == BaselineModel::constant && !fit_constant_phase(base, o.level, error))
    return cleaning_fail(CleaningFitStatus::too_few_breaths, "baseline phase: " + error);

  const std::size_t last = std::min(kTransitionBaselineFitted, base.fitted.size());
  c.transition_baseline = std::accumulate(base.fitted.end() - static_cast<std::ptrdiff_t>(last), base.fitted.end(), 0.0) /
                          static_cast<double>(last);
  if (!fit_exponential_phase(trans, c.transition_baseline, o, c.transition_curve, error))
    return cleaning_fail(CleaningFitStatus::fit_failed, "transition phase: " + error);

  // The band of every window breath, in time order (the baseline phase comes first).
  signal::Series window;
  std::vector<double> lower, upper;
  for (const Phase* p : {&base, &trans})
    for (std::size_t i = 0; i < p->t_s.size(); ++i) {
      window.t_s.push_back(p->t_s[i] + o.onset_s);
      window.value.push_back(p->value[i]);
      lower.push_back(p->fitted[i] - p->half_width[i]);
      upper.push_back(p->fitted[i] + p->half_width[i]);
    }
  const std::size_t n_base = base.t_s.size();
  const std::string band = "outside the " + percent(o.level) + " prediction band of the ";
  signal::Cleaned cleaned = signal::remove_outside_band(window, lower, upper, "");
  if (cleaned.status != signal::CleaningStatus::ok) return cleaning_fail(CleaningFitStatus::bad_input, cleaned.message);
  for (signal::RemovedBreath& r : cleaned.removed) {
    r.reason = band + (r.index < n_base ? std::string(to_string(c.baseline_model)) + " baseline fit" : "transition fit");
    r.index = index[r.index];
  }
  c.kept = std::move(cleaned.kept);
  c.removed = std::move(cleaned.removed);
  return c;
}

}  // namespace physiod::kinetics
