// Smoothing and averaging of gas-exchange series after the 1-s interpolation
// (METHOD.md section 2, data handling; the seed smooths with a median filter): a centred
// median filter and moving average (same length as the input), a rolling average (only
// the full windows, as zoo::rollmean, which whippr's "rolling" average calls) and bin
// averages (whippr's perform_average(type = "bin")).
// Pure: value types in and out. Times in seconds, values in any unit.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "model/signal/resample.h"

namespace physiod::signal {

enum class FilterStatus { ok, bad_window, empty, not_finite, size_mismatch };

struct Filtered {
  FilterStatus status = FilterStatus::ok;
  std::string message;
  std::vector<double> value;
};

// Centred windows of `window` samples (odd, >= 1). At the ends the window is truncated to
// the samples that exist (MATLAB medfilt1's 'truncate'), so the output has the input's
// length; an even count at an end takes the mean of the two middle values.
Filtered median_filter(const std::vector<double>& v, std::size_t window);
Filtered moving_average(const std::vector<double>& v, std::size_t window);

struct Averaged {
  FilterStatus status = FilterStatus::ok;
  std::string message;
  Series series;                 // one point per window or bin
  std::vector<std::size_t> count; // samples in each point
};

// The mean of every run of `window` consecutive samples (1 <= window <= n): n - window + 1
// points, each at the mean time of its window (a centred window on a regular grid).
Averaged rolling_average(const Series& s, std::size_t window);

// Which bin a time falls in, k in bins of width bin_s from origin_s:
//  nearest: k = round((t - origin) / bin_s), ties to the even k (R's round, early whippr
//           versions), so the bin labelled k * bin_s holds the samples within half a bin
//           of it (5-s bins of a 1-s grid: t - 2 .. t + 2);
//  ceiling: k = ceil((t - origin) / bin_s), the bin ((k - 1) bin_s, k bin_s] labelled at
//           its end (whippr's bin_method = "ceiling"; the rule whippr 0.1.4 used for the
//           published figures of data/whippr/REFERENCE.md, which it reproduces).
enum class BinRule { nearest, ceiling };

struct BinOptions {
  double bin_s = 5.0;
  double origin_s = 0.0;   // a bin edge or centre, e.g. the onset of a transition
  BinRule rule = BinRule::nearest;
};

// The mean of the samples in each bin; the point's time is the bin's label
// origin_s + k * bin_s. Bins without samples are left out. The series must be finite and
// increasing in time.
Averaged bin_average(const Series& s, const BinOptions& options = {});

}  // namespace physiod::signal
