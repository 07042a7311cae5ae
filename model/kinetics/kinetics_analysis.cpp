// The whippr-style kinetics pipeline: clean, interpolate, ensemble, bin, baseline, fit.
#include "model/kinetics/kinetics_analysis.h"

#include <algorithm>
#include <cmath>

#include "model/signal/ensemble.h"
#include "model/text/number_format.h"

namespace physiod::kinetics {
namespace {

KineticsAnalysis analysis_fail(KineticsStatus s, std::string message) {
  KineticsAnalysis a;
  a.status = s;
  a.message = std::move(message);
  return a;
}

bool positive(double v) { return std::isfinite(v) && v > 0.0; }

}  // namespace

std::string check_kinetics_options(const KineticsOptions& o) {
  if (o.onsets_s.empty()) return "no onsets";
  for (std::size_t i = 0; i < o.onsets_s.size(); ++i) {
    if (!std::isfinite(o.onsets_s[i])) return "onset " + std::to_string(i + 1) + " is not finite";
    if (i > 0 && !(o.onsets_s[i] > o.onsets_s[i - 1])) return "the onsets must increase";
  }
  if (!positive(o.pre_onset_s)) return "the window before the onset must be a positive number of seconds";
  if (!positive(o.transition_s)) return "the transition must be a positive number of seconds";
  if (!positive(o.baseline_s) || o.baseline_s > o.pre_onset_s)
    return "the baseline (" + text::significant(o.baseline_s) + " s) must be positive and within the window before the onset (" +
           text::significant(o.pre_onset_s) + " s)";
  if (!std::isfinite(o.phase1_s) || o.phase1_s < 0.0) return "phase I must be 0 s or longer";
  if (!std::isfinite(o.fit_window_s) || o.fit_window_s <= o.phase1_s || o.fit_window_s > o.transition_s)
    return "the fit window must end after phase I (" + text::significant(o.phase1_s) + " s) and within the transition (" +
           text::significant(o.transition_s) + " s)";
  if (!(o.cleaning_level > 0.0 && o.cleaning_level < 1.0)) return "the cleaning level must be in (0, 1)";
  if (!(o.level > 0.0 && o.level < 1.0)) return "the confidence level must be in (0, 1)";
  if (!o.baseline_models.empty() && o.baseline_models.size() != o.onsets_s.size())
    return std::to_string(o.baseline_models.size()) + " baseline fits for " + std::to_string(o.onsets_s.size()) +
           " onsets (give one per onset, or none)";
  if (!positive(o.bin_s) || o.bin_s > o.fit_window_s - o.phase1_s) return "the bin must be positive and fit in the fit window";
  if (!std::isfinite(o.edge_tolerance_s) || o.edge_tolerance_s < 0.0) return "the edge tolerance must be 0 s or more";
  if (o.cleaning == CleaningMethod::local_sd && (o.local_sd.half_width < 1 || !positive(o.local_sd.k_sd)))
    return "the local rule needs at least 1 neighbour either side and k > 0";
  return "";
}

namespace {

BaselineModel automatic_baseline_model(const KineticsOptions& o, std::size_t i) {
  if (i == 0) return BaselineModel::constant;
  const double previous_end = o.onsets_s[i - 1] + o.transition_s;
  const double window_start = o.onsets_s[i] - o.pre_onset_s;
  return previous_end >= window_start - o.edge_tolerance_s ? BaselineModel::exponential : BaselineModel::constant;
}

signal::Series window_of(const signal::Series& s, double from_s, double to_s, std::vector<std::size_t>& index) {
  signal::Series w;
  index.clear();
  for (std::size_t i = 0; i < s.t_s.size(); ++i)
    if (s.t_s[i] >= from_s && s.t_s[i] <= to_s) {
      w.t_s.push_back(s.t_s[i]);
      w.value.push_back(s.value[i]);
      index.push_back(i);
    }
  return w;
}

}  // namespace

std::string_view to_string(CleaningMethod m) {
  switch (m) {
    case CleaningMethod::prediction_band: return "prediction band";
    case CleaningMethod::local_sd: return "local mean +- k SD";
    case CleaningMethod::none: return "none";
  }
  return "unknown";
}

std::string_view to_string(KineticsStatus s) {
  switch (s) {
    case KineticsStatus::ok: return "ok";
    case KineticsStatus::bad_options: return "bad options";
    case KineticsStatus::bad_series: return "bad series";
    case KineticsStatus::outside_record: return "outside the record";
    case KineticsStatus::cleaning_failed: return "cleaning failed";
    case KineticsStatus::too_few_bins: return "too few bins";
    case KineticsStatus::fit_failed: return "fit failed";
  }
  return "unknown";
}

KineticsAnalysis analyse_kinetics(const signal::Series& breaths, const KineticsOptions& o) {
  if (const std::string p = check_kinetics_options(o); !p.empty()) return analysis_fail(KineticsStatus::bad_options, p);
  if (const signal::Resampled c = signal::check_series(breaths); c.status != signal::ResampleStatus::ok)
    return analysis_fail(KineticsStatus::bad_series, c.message);
  const double t_first = breaths.t_s.front(), t_last = breaths.t_s.back();

  KineticsAnalysis a;
  std::vector<signal::Series> kept;
  for (std::size_t i = 0; i < o.onsets_s.size(); ++i) {
    const double onset = o.onsets_s[i];
    const double from = onset - o.pre_onset_s, to = onset + o.transition_s;
    const std::string which = "transition " + std::to_string(i + 1) + " (onset " + text::significant(onset) + " s)";
    if (from < t_first - o.edge_tolerance_s)
      return analysis_fail(KineticsStatus::outside_record, which + " starts at " + text::significant(from) +
                                                               " s, before the record (first breath at " + text::significant(t_first) + " s)");
    if (to > t_last + o.edge_tolerance_s)
      return analysis_fail(KineticsStatus::outside_record, which + " runs to " + text::significant(to) +
                                                               " s, past the end of the record (last breath at " + text::significant(t_last) + " s)");

    TransitionReport report;
    report.onset_s = onset;
    std::vector<std::size_t> index;
    const signal::Series window = window_of(breaths, from, to, index);
    report.breaths = window.t_s.size();
    if (window.t_s.empty())
      return analysis_fail(KineticsStatus::cleaning_failed, which + ": no breaths in " + text::significant(from) + " to " + text::significant(to) + " s");
    switch (o.cleaning) {
      case CleaningMethod::prediction_band: {
        TransitionCleaningOptions co;
        co.onset_s = onset;
        co.pre_onset_s = o.pre_onset_s;
        co.transition_s = o.transition_s;
        co.level = o.cleaning_level;
        co.baseline_model = o.baseline_models.empty() ? automatic_baseline_model(o, i) : o.baseline_models[i];
        co.hold_before_delay = o.cleaning_hold_before_delay;
        TransitionCleaning c = clean_transition(window, co);
        if (c.status != CleaningFitStatus::ok)
          return analysis_fail(KineticsStatus::cleaning_failed, which + ": outlier cleaning failed: " + c.message);
        for (signal::RemovedBreath& r : c.removed) r.index = index[r.index];
        report.baseline_model = c.baseline_model;
        report.removed = std::move(c.removed);
        report.note = std::move(c.note);
        kept.push_back(std::move(c.kept));
        break;
      }
      case CleaningMethod::local_sd: {
        signal::Cleaned c = signal::clean_local_sd(window, o.local_sd);
        if (c.status != signal::CleaningStatus::ok)
          return analysis_fail(KineticsStatus::cleaning_failed, which + ": outlier cleaning failed: " + c.message);
        for (signal::RemovedBreath& r : c.removed) r.index = index[r.index];
        report.removed = std::move(c.removed);
        kept.push_back(std::move(c.kept));
        break;
      }
      case CleaningMethod::none: kept.push_back(window); break;
    }
    a.transitions.push_back(std::move(report));
  }

  const signal::Ensemble e = signal::ensemble_average(kept, o.onsets_s, {-o.pre_onset_s, o.transition_s, 1.0});
  if (e.status != signal::EnsembleStatus::ok) return analysis_fail(KineticsStatus::bad_series, "ensemble: " + e.message);
  a.ensemble = e.average;
  const signal::Averaged b = signal::bin_average(a.ensemble, {o.bin_s, 0.0, o.bin_rule});
  if (b.status != signal::FilterStatus::ok) return analysis_fail(KineticsStatus::bad_series, "bins: " + b.message);
  a.bins = b.series;

  // A small tolerance keeps the bins on the window edges (labels are multiples of bin_s).
  const double eps = 1e-9 * o.bin_s;
  std::vector<double> baseline_values, fit_t_s, fit_values;
  for (std::size_t k = 0; k < a.bins.t_s.size(); ++k) {
    const double t = a.bins.t_s[k];
    if (t >= -o.baseline_s - eps && t <= eps) baseline_values.push_back(a.bins.value[k]);
    if (t >= o.phase1_s - eps && t <= o.fit_window_s + eps) {
      fit_t_s.push_back(t);
      fit_values.push_back(a.bins.value[k]);
    }
  }
  a.baseline = fit_constant(baseline_values, o.level);
  if (a.baseline.status != FitStatus::ok)
    return analysis_fail(KineticsStatus::too_few_bins, "baseline (" + std::to_string(baseline_values.size()) +
                                                           " bins in -" + text::significant(o.baseline_s) + " to 0 s): " + a.baseline.message);
  MonoExponentialOptions fo;
  fo.baseline = a.baseline.mean.estimate;
  fo.level = o.level;
  a.fit = fit_mono_exponential(fit_t_s, fit_values, fo);
  if (a.fit.status == FitStatus::too_few_points)
    return analysis_fail(KineticsStatus::too_few_bins, "fit window: " + a.fit.message);
  if (a.fit.status != FitStatus::ok)
    return analysis_fail(KineticsStatus::fit_failed, "the mono-exponential fit failed (" +
                                                         std::string(to_string(a.fit.status)) + "): " + a.fit.message);
  return a;
}

}  // namespace physiod::kinetics
