// The streaming linear interpolation and the phase hold of streaming_resampler.h.
#include "model/signal/streaming_resampler.h"

#include <cmath>
#include <limits>

#include "model/text/number_format.h"

namespace physiod::signal {

std::string validate(const StreamingResamplerOptions& o) {
  if (!(std::isfinite(o.period_s) && o.period_s > 0.0)) return "the grid period must be a positive number of seconds";
  if (!(o.max_gap_s > 0.0)) return "the largest gap must be a positive number of seconds (or infinity)";
  return "";
}

StreamingResamplerCreated StreamingResampler::create(const StreamingResamplerOptions& options) {
  StreamingResamplerCreated r;
  r.message = validate(options);
  if (r.message.empty()) r.resampler = StreamingResampler(options);
  return r;
}

ResampleFeed StreamingResampler::feed(double t_s, double value) {
  ResampleFeed r;
  if (!std::isfinite(t_s) || !std::isfinite(value)) {
    r.status = ResampleFeedStatus::refused;
    r.message = "not finite (t " + text::shortest(t_s) + " s, value " + text::shortest(value) + ")";
    return r;
  }
  if (last_ && !(t_s > last_->t_s)) {
    r.status = ResampleFeedStatus::refused;
    r.message = "time " + text::shortest(t_s) + " s is not after the previous breath's " + text::shortest(last_->t_s) + " s";
    return r;
  }
  if (!last_) {
    // The first grid point at or after the first breath: ceil, corrected for rounding.
    long k = static_cast<long>(std::ceil(t_s / options_.period_s));
    while (grid_t(k) < t_s) ++k;
    while (grid_t(k - 1) >= t_s) --k;
    next_k_ = k;
    if (grid_t(k) == t_s) {
      r.points.push_back({k, t_s, value});
      ++next_k_;
    }
    last_ = Breath{t_s, value};
    return r;
  }
  const Breath a = *last_;
  const bool gap = t_s - a.t_s > options_.max_gap_s;
  for (; grid_t(next_k_) <= t_s; ++next_k_) {
    const double t = grid_t(next_k_);
    double y;
    if (t == t_s) {
      y = value;
    } else if (gap) {
      y = std::numeric_limits<double>::quiet_NaN();
    } else {
      const double w = (t - a.t_s) / (t_s - a.t_s);
      y = (1.0 - w) * a.value + w * value;
    }
    r.points.push_back({next_k_, t, y});
  }
  last_ = Breath{t_s, value};
  return r;
}

bool PhaseHold::change(double t_s, double code) {
  if (!std::isfinite(t_s) || !std::isfinite(code)) return false;
  if (last_change_t_s_ && !(t_s > *last_change_t_s_)) return false;
  changes_.push_back({t_s, code});
  last_change_t_s_ = t_s;
  return true;
}

double PhaseHold::at(double t_s) {
  if (changes_.empty() || !std::isfinite(t_s) || (last_query_t_s_ && t_s < *last_query_t_s_))
    return std::numeric_limits<double>::quiet_NaN();
  last_query_t_s_ = t_s;
  while (changes_.size() > 1 && changes_[1].t_s <= t_s) changes_.pop_front();
  return changes_.front().code;
}

}  // namespace physiod::signal
