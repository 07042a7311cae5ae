// The rolling median +- k scaled MAD of online_breath_filter.h.
#include "model/signal/online_breath_filter.h"

#include <algorithm>
#include <cmath>

#include "model/text/number_format.h"

namespace physiod::signal {

namespace {

constexpr double kMadToSd = 1.4826;  // 1 / Phi^-1(0.75)

// The median of v (reordered): the middle value, or the mean of the two middle values.
double median_of(std::vector<double>& v) {
  const std::size_t n = v.size();
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(n / 2);
  std::nth_element(v.begin(), mid, v.end());
  const double upper = *mid;
  if (n % 2 == 1) return upper;
  const double lower = *std::max_element(v.begin(), mid);
  return 0.5 * (lower + upper);
}

bool finite_nonnegative(double x) { return std::isfinite(x) && x >= 0.0; }

}  // namespace

std::string validate(const OnlineBreathFilterOptions& o) {
  if (o.min_count < 3) return "the minimum count must be at least 3 breaths (a median and a MAD need them)";
  if (o.window < o.min_count) return "the window must hold at least the minimum count of breaths";
  if (!(std::isfinite(o.k) && o.k > 0.0)) return "k must be a positive number of SDs";
  if (!finite_nonnegative(o.floor_relative) || !finite_nonnegative(o.floor_absolute))
    return "the scale floors must be 0 or more";
  return "";
}

std::string_view to_string(BandCentre c) {
  switch (c) {
    case BandCentre::median: return "median";
    case BandCentre::trend: return "trend";
  }
  return "unknown";
}

std::string_view to_string(BreathVerdict v) {
  switch (v) {
    case BreathVerdict::accepted: return "accepted";
    case BreathVerdict::outlier: return "outlier";
    case BreathVerdict::warming_up: return "warming_up";
    case BreathVerdict::bad_input: return "bad_input";
  }
  return "unknown";
}

OnlineBreathFilterCreated OnlineBreathFilter::create(const OnlineBreathFilterOptions& options) {
  OnlineBreathFilterCreated r;
  r.message = validate(options);
  if (r.message.empty()) r.filter = OnlineBreathFilter(options);
  return r;
}

OnlineBreathFilter::OnlineBreathFilter(const OnlineBreathFilterOptions& o)
    : options_(o), ring_(static_cast<std::size_t>(o.window), 0.0), ring_t_(ring_.size(), 0.0) {
  work_.reserve(ring_.size());
  slopes_.reserve(ring_.size());
}

BreathJudgement OnlineBreathFilter::feed(double t_s, double value) {
  BreathJudgement j;
  if (!std::isfinite(t_s) || !std::isfinite(value)) {
    j.verdict = BreathVerdict::bad_input;
    j.reason = "not finite (t " + text::shortest(t_s) + " s, value " + text::shortest(value) + ")";
    return j;
  }
  if (last_t_s_ && !(t_s > *last_t_s_)) {
    j.verdict = BreathVerdict::bad_input;
    j.reason = "time " + text::shortest(t_s) + " s is not after the previous breath's " + text::shortest(*last_t_s_) + " s";
    return j;
  }
  j.window_count = count_;
  if (count_ < static_cast<std::size_t>(options_.min_count)) {
    j.verdict = BreathVerdict::warming_up;
    j.reason = std::to_string(count_) + " of " + std::to_string(options_.min_count) + " breaths before judging";
  } else {
    const auto n = static_cast<std::ptrdiff_t>(count_);
    if (options_.centre == BandCentre::median) {
      work_.assign(ring_.begin(), ring_.begin() + n);
      j.centre = median_of(work_);
      for (double& x : work_) x = std::abs(x - j.centre);
    } else {
      // Repeated median: beta = med_a med_{b != a} (x_b - x_a) / (t_b - t_a); the level at
      // t_s is med_a (x_a + beta (t_s - t_a)); the residuals are about that line.
      work_.clear();
      for (std::ptrdiff_t a = 0; a < n; ++a) {
        slopes_.clear();
        for (std::ptrdiff_t b = 0; b < n; ++b)
          if (b != a) slopes_.push_back((ring_[b] - ring_[a]) / (ring_t_[b] - ring_t_[a]));
        work_.push_back(median_of(slopes_));
      }
      const double beta = median_of(work_);
      for (std::ptrdiff_t a = 0; a < n; ++a) work_[a] = ring_[a] + beta * (t_s - ring_t_[a]);
      j.centre = median_of(work_);
      for (double& x : work_) x = std::abs(x - j.centre);
    }
    const double sd_mad = kMadToSd * median_of(work_);
    j.scale = std::max({sd_mad, options_.floor_relative * std::abs(j.centre), options_.floor_absolute});
    j.lo = j.centre - options_.k * j.scale;
    j.hi = j.centre + options_.k * j.scale;
    const bool inside = value >= j.lo && value <= j.hi;
    j.verdict = inside ? BreathVerdict::accepted : BreathVerdict::outlier;
    if (!inside)
      j.reason = text::shortest(value) + (value > j.hi ? " above " : " below ") + std::string(to_string(options_.centre)) + " " + text::shortest(j.centre) +
                 " +- " + text::shortest(options_.k) + " x " + text::shortest(j.scale) + " of the last " +
                 std::to_string(count_) + " breaths (band " + text::shortest(j.lo) + " to " + text::shortest(j.hi) + ")";
  }
  ring_[next_] = value;
  ring_t_[next_] = t_s;
  next_ = (next_ + 1) % ring_.size();
  count_ = std::min(count_ + 1, ring_.size());
  last_t_s_ = t_s;
  return j;
}

}  // namespace physiod::signal
