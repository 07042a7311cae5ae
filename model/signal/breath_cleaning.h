// Outlier removal from a breath-by-breath series (METHOD.md section 2, data handling:
// "remove outliers, interpolate to 1 s, then filter"). Two rules:
//  - a band around a local model: breaths outside [lower_i, upper_i] are removed. The
//    band comes from a fit (whippr's prediction-band cleaning: the baseline and the
//    transition of each window fitted separately, the band at a chosen level; that fit is
//    model/kinetics/transition_cleaning.h, which calls remove_outside_band);
//  - the local mean +- k SD: each breath is compared with the mean and SD of its
//    neighbours (h breaths either side, the breath itself left out so that it cannot
//    widen its own band), the rule of kinetics studies since Lamarra et al. 1987
//    (J Appl Physiol 62(5):2003-2012), there with k = 4.
// Pure: value types in and out. Times in seconds, values in any unit.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "model/signal/resample.h"

namespace physiod::signal {

struct RemovedBreath {
  std::size_t index = 0;   // in the series given
  double t_s = 0.0;
  double value = 0.0;
  double lower = 0.0;      // the band it fell outside
  double upper = 0.0;
  std::string reason;
};

enum class CleaningStatus { ok, bad_input, too_few_breaths };

struct Cleaned {
  CleaningStatus status = CleaningStatus::ok;
  std::string message;
  Series kept;                        // the breaths left, in order
  std::vector<RemovedBreath> removed; // in order of index
};

// Removes breath i when value_i < lower[i] or value_i > upper[i] (a breath on the edge
// stays). `reason` is copied into each removal. bad_input when the sizes differ, a time,
// value or bound is not finite, the times do not increase, or lower > upper somewhere.
// An empty series gives an empty result.
Cleaned remove_outside_band(const Series& s, const std::vector<double>& lower, const std::vector<double>& upper,
                            const std::string& reason);

struct LocalSdOptions {
  int half_width = 5;   // neighbours either side (fewer at the ends of the series)
  double k_sd = 3.0;    // removed beyond mean +- k_sd * sd of the neighbours
};

// The local mean +- k SD rule, one pass (the neighbours are the raw breaths, outliers
// among them included). too_few_breaths when a breath has fewer than 3 neighbours
// (a series of 3 breaths or fewer); bad_input for half_width < 1, k_sd <= 0, a series
// that is not finite or not the same length in times and values.
Cleaned clean_local_sd(const Series& s, const LocalSdOptions& options = {});

}  // namespace physiod::signal
