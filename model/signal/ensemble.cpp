// Ensemble average of transitions aligned at their onsets.
#include "model/signal/ensemble.h"

#include <cmath>

namespace physiod::signal {
namespace {

Ensemble ensemble_fail(EnsembleStatus s, std::string message) {
  Ensemble e;
  e.status = s;
  e.message = std::move(message);
  return e;
}

}  // namespace

Ensemble ensemble_average(const std::vector<Series>& transitions, const std::vector<double>& onsets_s,
                          const EnsembleOptions& o) {
  if (!(o.step_s > 0.0) || !std::isfinite(o.from_s) || !std::isfinite(o.to_s) || !std::isfinite(o.step_s) ||
      !(o.to_s >= o.from_s))
    return ensemble_fail(EnsembleStatus::bad_options, "the grid needs from_s <= to_s and a positive step");
  if (transitions.empty()) return ensemble_fail(EnsembleStatus::no_transitions, "no transitions");
  if (transitions.size() != onsets_s.size())
    return ensemble_fail(EnsembleStatus::bad_options, "one onset per transition is needed");
  // The tolerance keeps the last grid point when (to - from) / step falls a rounding error short.
  const auto n = static_cast<std::size_t>(std::floor((o.to_s - o.from_s) / o.step_s + 1e-9)) + 1;
  Ensemble e;
  e.average.t_s.resize(n);
  e.average.value.assign(n, 0.0);
  for (std::size_t k = 0; k < n; ++k) e.average.t_s[k] = o.from_s + static_cast<double>(k) * o.step_s;
  for (std::size_t i = 0; i < transitions.size(); ++i) {
    if (!std::isfinite(onsets_s[i]))
      return ensemble_fail(EnsembleStatus::bad_options, "onset " + std::to_string(i + 1) + " is not finite");
    const Resampled r = interpolate_linear(transitions[i], Grid{onsets_s[i] + o.from_s, o.step_s, n});
    if (r.status != ResampleStatus::ok)
      return ensemble_fail(EnsembleStatus::bad_series, "transition " + std::to_string(i + 1) + ": " + r.message);
    for (std::size_t k = 0; k < n; ++k) e.average.value[k] += r.value[k] / static_cast<double>(transitions.size());
    e.each.push_back(r.value);
  }
  return e;
}

}  // namespace physiod::signal
