// Linear interpolation and zero-order hold onto a regular grid.
#include "model/signal/resample.h"

#include <algorithm>
#include <cmath>

namespace physiod::signal {

Resampled check_series(const Series& s) {
  Resampled r;
  if (s.t_s.size() != s.value.size()) {
    r.status = ResampleStatus::size_mismatch;
    r.message = "times and values differ in length";
  } else if (s.t_s.empty()) {
    r.status = ResampleStatus::empty;
    r.message = "no samples";
  } else {
    for (std::size_t i = 0; i < s.t_s.size(); ++i) {
      if (!std::isfinite(s.t_s[i]) || !std::isfinite(s.value[i])) {
        r.status = ResampleStatus::not_finite;
        r.message = "sample " + std::to_string(i) + " is not finite";
        return r;
      }
      if (i > 0 && !(s.t_s[i] > s.t_s[i - 1])) {
        r.status = ResampleStatus::not_increasing;
        r.message = "time does not increase at sample " + std::to_string(i);
        return r;
      }
    }
  }
  return r;
}

Resampled interpolate_linear(const Series& s, const Grid& grid) {
  Resampled r = check_series(s);
  if (r.status != ResampleStatus::ok) return r;
  r.value.resize(grid.n);
  std::size_t j = 0;  // s.t_s[j] <= t < s.t_s[j+1] once inside the span
  for (std::size_t k = 0; k < grid.n; ++k) {
    const double t = grid.at(k);
    while (j + 1 < s.t_s.size() && s.t_s[j + 1] <= t) ++j;
    if (t <= s.t_s.front()) {
      r.value[k] = s.value.front();
    } else if (j + 1 >= s.t_s.size()) {
      r.value[k] = s.value.back();
    } else {
      const double w = (t - s.t_s[j]) / (s.t_s[j + 1] - s.t_s[j]);
      r.value[k] = (1.0 - w) * s.value[j] + w * s.value[j + 1];
    }
  }
  return r;
}

Resampled hold_previous(const Series& s, const Grid& grid) {
  Resampled r = check_series(s);
  if (r.status != ResampleStatus::ok) return r;
  r.value.resize(grid.n);
  std::size_t j = 0;
  for (std::size_t k = 0; k < grid.n; ++k) {
    const double t = grid.at(k);
    while (j + 1 < s.t_s.size() && s.t_s[j + 1] <= t) ++j;
    r.value[k] = s.value[j];
  }
  return r;
}

}  // namespace physiod::signal
