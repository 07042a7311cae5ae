// Median filter, moving, rolling and bin averages (see the header for the edge rules).
#include "model/signal/filters.h"

#include <algorithm>
#include <cmath>
#include <map>

namespace physiod::signal {
namespace {

Filtered check_window(const std::vector<double>& v, std::size_t window) {
  Filtered f;
  if (window == 0 || window % 2 == 0) {
    f.status = FilterStatus::bad_window;
    f.message = "the window must be an odd number of samples (got " + std::to_string(window) + ")";
  } else if (v.empty()) {
    f.status = FilterStatus::empty;
    f.message = "no samples";
  } else if (!std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); })) {
    f.status = FilterStatus::not_finite;
    f.message = "a sample is not finite";
  }
  return f;
}

// Applies `reduce` to the truncated centred window [i - h, i + h] of every sample.
template <typename Reduce>
Filtered centred(const std::vector<double>& v, std::size_t window, Reduce reduce) {
  Filtered f = check_window(v, window);
  if (f.status != FilterStatus::ok) return f;
  const std::size_t h = window / 2, n = v.size();
  f.value.resize(n);
  std::vector<double> buf;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t from = i >= h ? i - h : 0, to = std::min(n - 1, i + h);
    buf.assign(v.begin() + static_cast<std::ptrdiff_t>(from), v.begin() + static_cast<std::ptrdiff_t>(to + 1));
    f.value[i] = reduce(buf);
  }
  return f;
}

Averaged averaged_fail(FilterStatus s, std::string message) {
  Averaged a;
  a.status = s;
  a.message = std::move(message);
  return a;
}

// A series error from check_series as an averaging status.
bool series_ok(const Series& s, Averaged& out) {
  const Resampled c = check_series(s);
  if (c.status == ResampleStatus::ok) return true;
  const FilterStatus st = c.status == ResampleStatus::empty          ? FilterStatus::empty
                          : c.status == ResampleStatus::size_mismatch ? FilterStatus::size_mismatch
                                                                      : FilterStatus::not_finite;
  out = averaged_fail(st, c.message);
  return false;
}

// round() with ties to even, like R's round and IEC 60559 (whippr's bins).
double round_half_even(double x) {
  const double r = std::round(x);  // ties away from zero
  if (std::abs(x - std::trunc(x)) == 0.5 && std::fmod(r, 2.0) != 0.0) return r - std::copysign(1.0, x);
  return r;
}

}  // namespace

Filtered median_filter(const std::vector<double>& v, std::size_t window) {
  return centred(v, window, [](std::vector<double>& w) {
    const std::size_t mid = w.size() / 2;
    std::nth_element(w.begin(), w.begin() + static_cast<std::ptrdiff_t>(mid), w.end());
    if (w.size() % 2 == 1) return w[mid];
    const double upper = w[mid];
    const double lower = *std::max_element(w.begin(), w.begin() + static_cast<std::ptrdiff_t>(mid));
    return 0.5 * (lower + upper);
  });
}

Filtered moving_average(const std::vector<double>& v, std::size_t window) {
  return centred(v, window, [](const std::vector<double>& w) {
    double sum = 0.0;
    for (double x : w) sum += x;
    return sum / static_cast<double>(w.size());
  });
}

Averaged rolling_average(const Series& s, std::size_t window) {
  Averaged a;
  if (!series_ok(s, a)) return a;
  const std::size_t n = s.t_s.size();
  if (window == 0 || window > n)
    return averaged_fail(FilterStatus::bad_window, "the window must hold 1 to " + std::to_string(n) + " samples (got " +
                                                       std::to_string(window) + ")");
  const double w = static_cast<double>(window);
  double sum_t = 0.0, sum_v = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    sum_t += s.t_s[i];
    sum_v += s.value[i];
    if (i + 1 < window) continue;
    if (i >= window) {
      sum_t -= s.t_s[i - window];
      sum_v -= s.value[i - window];
    }
    a.series.t_s.push_back(sum_t / w);
    a.series.value.push_back(sum_v / w);
    a.count.push_back(window);
  }
  return a;
}

Averaged bin_average(const Series& s, const BinOptions& o) {
  Averaged a;
  if (!(o.bin_s > 0.0) || !std::isfinite(o.bin_s) || !std::isfinite(o.origin_s))
    return averaged_fail(FilterStatus::bad_window, "the bin width must be a positive number of seconds");
  if (!series_ok(s, a)) return a;
  std::map<long long, std::pair<double, std::size_t>> bins;  // k -> (sum, count)
  for (std::size_t i = 0; i < s.t_s.size(); ++i) {
    const double x = (s.t_s[i] - o.origin_s) / o.bin_s;
    const double k = o.rule == BinRule::nearest ? round_half_even(x) : std::ceil(x);
    auto& b = bins[static_cast<long long>(k)];
    b.first += s.value[i];
    ++b.second;
  }
  for (const auto& [k, b] : bins) {
    a.series.t_s.push_back(o.origin_s + static_cast<double>(k) * o.bin_s);
    a.series.value.push_back(b.first / static_cast<double>(b.second));
    a.count.push_back(b.second);
  }
  return a;
}

}  // namespace physiod::signal
