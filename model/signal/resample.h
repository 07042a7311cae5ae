// Resampling of irregular records onto a regular grid (breath-by-breath -> 1 s).
// Pure: value types in, value types out. Times in seconds, any unit for values.
#pragma once

#include <string>
#include <vector>

namespace physiod::signal {

// An irregularly sampled channel: strictly increasing times t_s with one value each.
struct Series {
  std::vector<double> t_s;
  std::vector<double> value;
};

enum class ResampleStatus { ok, empty, not_increasing, not_finite, size_mismatch };

struct Resampled {
  ResampleStatus status = ResampleStatus::ok;
  std::string message;
  std::vector<double> value;  // value[k] at grid time t0_s + k * step_s
};

// A regular grid: n points from t0_s, step_s apart.
struct Grid {
  double t0_s = 0.0;
  double step_s = 1.0;
  std::size_t n = 0;
  double at(std::size_t k) const { return t0_s + static_cast<double>(k) * step_s; }
};

// The checks every function here makes (equal lengths, at least one sample, finite
// values, strictly increasing times): ok with no values, or the first problem found.
Resampled check_series(const Series& s);

// Linear interpolation between samples (outputs: one value per breath); outside the
// sampled span the first / last value is held.
Resampled interpolate_linear(const Series& s, const Grid& grid);

// Zero-order hold (inputs: a value holds until the next change event); before the
// first event the first value is held (the subject is at rest before the record).
Resampled hold_previous(const Series& s, const Grid& grid);

}  // namespace physiod::signal
