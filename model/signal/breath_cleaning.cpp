// Outlier removal from breath series: outside a given band, and the local mean +- k SD rule.
#include "model/signal/breath_cleaning.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace physiod::signal {
namespace {

Cleaned clean_fail(CleaningStatus s, std::string message) {
  Cleaned c;
  c.status = s;
  c.message = std::move(message);
  return c;
}

// An empty series is fine here (nothing to clean); any other check_series failure is not.
bool series_ok(const Series& s, Cleaned& out) {
  if (s.t_s.empty() && s.value.empty()) return true;
  const Resampled c = check_series(s);
  if (c.status == ResampleStatus::ok) return true;
  out = clean_fail(CleaningStatus::bad_input, c.message);
  return false;
}

}  // namespace

Cleaned remove_outside_band(const Series& s, const std::vector<double>& lower, const std::vector<double>& upper,
                            const std::string& reason) {
  const std::size_t n = s.t_s.size();
  if (s.value.size() != n || lower.size() != n || upper.size() != n)
    return clean_fail(CleaningStatus::bad_input, "the series and its band differ in length");
  Cleaned c;
  if (!series_ok(s, c)) return c;
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(lower[i]) || !std::isfinite(upper[i]) || lower[i] > upper[i])
      return clean_fail(CleaningStatus::bad_input, "the band at breath " + std::to_string(i) + " is not an interval");
    if (s.value[i] < lower[i] || s.value[i] > upper[i]) {
      c.removed.push_back({i, s.t_s[i], s.value[i], lower[i], upper[i], reason});
    } else {
      c.kept.t_s.push_back(s.t_s[i]);
      c.kept.value.push_back(s.value[i]);
    }
  }
  return c;
}

Cleaned clean_local_sd(const Series& s, const LocalSdOptions& o) {
  const std::size_t n = s.t_s.size();
  if (s.value.size() != n) return clean_fail(CleaningStatus::bad_input, "times and values differ in length");
  if (o.half_width < 1 || !(o.k_sd > 0.0) || !std::isfinite(o.k_sd))
    return clean_fail(CleaningStatus::bad_input, "the local rule needs half_width >= 1 and k_sd > 0");
  if (Cleaned bad; !series_ok(s, bad)) return bad;
  if (n < 4)
    return clean_fail(CleaningStatus::too_few_breaths,
                      std::to_string(n) + " breaths: the local rule needs at least 3 neighbours per breath");
  const std::size_t h = static_cast<std::size_t>(o.half_width);
  std::vector<double> lower(n), upper(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t from = i >= h ? i - h : 0;
    const std::size_t to = std::min(n - 1, i + h);
    double sum = 0.0, sum2 = 0.0;
    int count = 0;
    for (std::size_t j = from; j <= to; ++j) {
      if (j == i) continue;
      sum += s.value[j];
      ++count;
    }
    const double mean = sum / count;
    for (std::size_t j = from; j <= to; ++j)
      if (j != i) sum2 += (s.value[j] - mean) * (s.value[j] - mean);
    const double sd = std::sqrt(sum2 / (count - 1));
    lower[i] = mean - o.k_sd * sd;
    upper[i] = mean + o.k_sd * sd;
  }
  char reason[96];
  std::snprintf(reason, sizeof reason, "beyond the local mean +- %g SD of %d breaths either side", o.k_sd, o.half_width);
  return remove_outside_band(s, lower, upper, reason);
}

}  // namespace physiod::signal
