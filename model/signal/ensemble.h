// Ensemble averaging of repeated transitions (whippr's perform_average(type =
// "ensemble"); the standard way to raise the signal-to-noise ratio of breath-by-breath
// kinetics, Lamarra et al. 1987, J Appl Physiol 62(5):2003-2012): each transition is
// interpolated linearly onto a 1-s grid of time relative to its onset, then the
// transitions are averaged sample by sample.
// Pure: value types in and out. Times in seconds, values in any unit.
#pragma once

#include <string>
#include <vector>

#include "model/signal/resample.h"

namespace physiod::signal {

struct EnsembleOptions {
  double from_s = -360.0;  // the grid relative to each onset: from_s, from_s + step_s, ..., to_s
  double to_s = 360.0;
  double step_s = 1.0;
};

enum class EnsembleStatus { ok, bad_options, no_transitions, bad_series };

struct Ensemble {
  EnsembleStatus status = EnsembleStatus::ok;
  std::string message;
  Series average;                         // t_s relative to the onset
  std::vector<std::vector<double>> each;  // each transition on the grid, in the order given
};

// transitions[i] holds the breaths of transition i (session times), onsets_s[i] its onset.
// Outside a transition's breaths the first / last value is held (interpolate_linear);
// whether the breaths cover the grid is the caller's check.
Ensemble ensemble_average(const std::vector<Series>& transitions, const std::vector<double>& onsets_s,
                          const EnsembleOptions& options = {});

}  // namespace physiod::signal
