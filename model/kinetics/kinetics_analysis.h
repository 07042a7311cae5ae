// The whole classical kinetics analysis of repeated step transitions, as whippr's
// vo2_kinetics(intensity_domain = "moderate") does it (whippr 0.1.x; METHOD.md section 2,
// the mono-exponential comparator of seed eq. 2.1):
//   1. per transition, clean the breaths of its window [onset - pre_onset_s, onset +
//      transition_s] (prediction band of transition_cleaning.h, or the local mean +- k SD,
//      or not at all), counting what is removed;
//   2. interpolate each transition's kept breaths to 1 s relative to its onset and
//      ensemble-average them (signal/ensemble.h);
//   3. bin-average the ensemble (5-s bins labelled at multiples of bin_s from the onset);
//   4. baseline = mean of the bins in [-baseline_s, 0], with its SE and interval;
//   5. fit the mono-exponential with that baseline held fixed to the bins in
//      [phase1_s, fit_window_s] (phase I, the cardiodynamic phase, excluded).
// Times in seconds: session time for the breaths and onsets, time from the onset for the
// ensemble, the bins and the fitted TD. Values in the channel's units.
// Pure: value types in and out.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "model/kinetics/mono_exponential.h"
#include "model/kinetics/transition_cleaning.h"
#include "model/signal/breath_cleaning.h"
#include "model/signal/filters.h"
#include "model/signal/resample.h"

namespace physiod::kinetics {

enum class CleaningMethod { prediction_band, local_sd, none };
std::string_view to_string(CleaningMethod m);

struct KineticsOptions {
  std::vector<double> onsets_s;   // session times of the steps, increasing
  double pre_onset_s = 360.0;     // the window before each onset that is cleaned and averaged
  double transition_s = 360.0;    // the window after it
  double baseline_s = 120.0;      // the baseline is the mean of the bins in [-baseline_s, 0]
  double phase1_s = 20.0;         // the fit starts here...
  double fit_window_s = 240.0;    // ...and ends here (both from the onset)
  CleaningMethod cleaning = CleaningMethod::prediction_band;
  double cleaning_level = 0.95;
  // One per onset; empty: automatic, i.e. exponential when the previous transition ends at
  // or after the start of this window (the baseline phase is its recovery, as in a square
  // wave), constant otherwise (whippr's c("linear", "exponential", "exponential") for
  // 3 square-wave transitions).
  std::vector<BaselineModel> baseline_models;
  // TransitionCleaningOptions::hold_before_delay. true: the piecewise eq. 2.1 (default);
  // false: whippr's formula, whose curve dips below the baseline before TD, so that a low
  // outlier in phase I can fall inside the band (seen on synthetic records).
  bool cleaning_hold_before_delay = true;
  signal::LocalSdOptions local_sd;         // for CleaningMethod::local_sd
  double bin_s = 5.0;
  // nearest: bins centred on their labels. ceiling (whippr 0.1.4, which reproduces its
  // published figures) labels each bin at its end, so a bin's mean belongs to a time
  // (bin_s - 1) / 2 s earlier than its label on a 1-s grid and TD comes out that much late
  // (2 s with 5-s bins; measured on synthetic records in tests/model/kinetics_test.cpp).
  signal::BinRule bin_rule = signal::BinRule::nearest;
  double level = 0.95;            // of the parameter intervals
  // A window may start before the first breath or end after the last by this much (the
  // edge breath is held there, as whippr's duplicated first breath is); more than that
  // and the transition is outside the record.
  double edge_tolerance_s = 10.0;
};

enum class KineticsStatus {
  ok,
  bad_options,
  bad_series,       // not finite, not increasing, empty
  outside_record,   // a transition window past the start or end of the record
  cleaning_failed,  // a transition's cleaning fit failed
  too_few_bins,     // not enough bins for the baseline or the fit
  fit_failed,       // the mono-exponential fit did not converge or is singular
};
std::string_view to_string(KineticsStatus s);

struct TransitionReport {
  double onset_s = 0.0;
  std::size_t breaths = 0;                      // in the window
  BaselineModel baseline_model = BaselineModel::constant;  // prediction-band cleaning only
  std::vector<signal::RemovedBreath> removed;   // index: into the breath series given
  std::string note;
};

struct KineticsAnalysis {
  KineticsStatus status = KineticsStatus::ok;
  std::string message;
  std::vector<TransitionReport> transitions;
  signal::Series ensemble;        // 1 s, time from the onset
  signal::Series bins;            // bin averages of the ensemble
  ConstantFit baseline;           // over the bins in [-baseline_s, 0]
  MonoExponentialFit fit;         // over the bins in [phase1_s, fit_window_s] (its `fitted` at those bins)
};

// The first problem with the options (named in words, e.g. "the onsets must increase"),
// or "" when there is none. analyse_kinetics checks them too (status bad_options).
std::string check_kinetics_options(const KineticsOptions& options);

KineticsAnalysis analyse_kinetics(const signal::Series& breaths, const KineticsOptions& options);

}  // namespace physiod::kinetics
