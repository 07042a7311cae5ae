// whippr's outlier cleaning of one transition window (whippr 0.1.x, detect_outliers /
// predict_bands): the window is the pre-onset "baseline" phase and the transition after
// the onset; each phase is fitted on its own and the breaths outside the prediction band
// of their phase's fit at the chosen level (0.95) are removed.
//  - baseline phase (onset - pre_onset_s <= t <= onset): either a constant (whippr's
//    "linear": a linear model with the slope set to 0) or, when the phase is the recovery
//    from the previous transition, a mono-exponential whose baseline is held at the mean
//    of its first 3 breaths (whippr's "exponential");
//  - transition phase (onset < t <= onset + transition_s): the mono-exponential of
//    mono_exponential.h, its baseline held at the mean of the last 10 fitted values of the
//    baseline phase.
// Bands: fitted +- t(1 - alpha/2, df) sqrt(g^T cov g + s^2) (mono_exponential.h), and for
// the constant mean +- t(1 - alpha/2, n - 1) s sqrt(1 + 1/n).
// Pure: value types in and out. Times in seconds (session time), values in any unit.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "model/kinetics/mono_exponential.h"
#include "model/signal/breath_cleaning.h"
#include "model/signal/resample.h"

namespace physiod::kinetics {

enum class BaselineModel { constant, exponential };
std::string_view to_string(BaselineModel m);

struct TransitionCleaningOptions {
  double onset_s = 0.0;
  double pre_onset_s = 360.0;    // whippr's protocol_baseline_length
  double transition_s = 360.0;   // whippr's protocol_transition_length
  double level = 0.95;           // whippr's cleaning_level
  BaselineModel baseline_model = BaselineModel::constant;
  // The form of the mono-exponential in both fits (MonoExponential::hold_before_delay):
  // true, the piecewise form of seed eq. 2.1; false, whippr's formula, which continues the
  // exponential below the baseline before TD (so its band there follows a dip that is not
  // in the data, and its TD and tau bend to fit the phase-I breaths).
  bool hold_before_delay = true;
};

enum class CleaningFitStatus { ok, bad_input, too_few_breaths, fit_failed };

struct TransitionCleaning {
  CleaningFitStatus status = CleaningFitStatus::ok;
  std::string message;           // why it failed
  std::string note;              // e.g. the exponential baseline fit failed and the constant was used
  std::size_t n_baseline = 0;    // breaths in each phase of the window
  std::size_t n_transition = 0;
  BaselineModel baseline_model = BaselineModel::constant;  // the one used
  double transition_baseline = 0.0;  // the baseline held in the transition fit
  MonoExponential transition_curve;  // times relative to the onset
  signal::Series kept;               // the window's breaths that stay (session times)
  std::vector<signal::RemovedBreath> removed;  // index: into the series given
};

TransitionCleaning clean_transition(const signal::Series& breaths, const TransitionCleaningOptions& options);

}  // namespace physiod::kinetics
