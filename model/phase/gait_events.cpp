// Shank gait events from the sagittal angular rate (gait_events.h).
#include "model/phase/gait_events.h"

#include <algorithm>

namespace physiod::phase {

double GaitEventDetector::threshold() const {
  if (peaks_seen_ == 0) return options_.min_peak_rads;
  const int n = std::min(peaks_seen_, static_cast<int>(recent_peaks_.size()));
  std::array<double, 5> v = recent_peaks_;
  std::nth_element(v.begin(), v.begin() + n / 2, v.begin() + n);
  return std::max(options_.min_peak_rads, options_.peak_share * v[static_cast<std::size_t>(n / 2)]);
}

GaitEventsOut GaitEventDetector::feed(double t_s, double w) {
  GaitEventsOut out;
  const auto emit = [&](GaitEventKind k, double t, double rate) {
    out.events[static_cast<std::size_t>(out.count++)] = {k, t, rate};
  };
  if (have_ic_ && w < fc_min_rads_) fc_min_rads_ = w, fc_min_t_s_ = t_s;
  switch (phase_) {
    case Phase::before_peak:
      if (w > threshold() && t_s - last_ms_t_s_ >= options_.min_stride_s) {
        phase_ = Phase::in_peak;
        peak_rads_ = w, peak_t_s_ = t_s;
      }
      break;
    case Phase::in_peak:
      if (w > peak_rads_) peak_rads_ = w, peak_t_s_ = t_s;
      if (w <= options_.peak_confirm_share * peak_rads_) {
        // The FC of the stance before this swing, dated back: the least w since its IC.
        if (have_ic_) emit(GaitEventKind::final_contact, fc_min_t_s_, fc_min_rads_);
        emit(GaitEventKind::mid_swing, peak_t_s_, peak_rads_);
        recent_peaks_[static_cast<std::size_t>(peaks_seen_ % static_cast<int>(recent_peaks_.size()))] = peak_rads_;
        ++peaks_seen_;
        last_ms_t_s_ = peak_t_s_;
        have_ic_ = false;
        phase_ = Phase::after_peak;
        after_min_rads_ = w, after_min_t_s_ = t_s;
      }
      break;
    case Phase::after_peak:
      if (w < after_min_rads_) after_min_rads_ = w, after_min_t_s_ = t_s;
      if (w >= after_min_rads_ + options_.min_rise_rads || t_s - last_ms_t_s_ >= options_.max_ic_after_ms_s) {
        emit(GaitEventKind::initial_contact, after_min_t_s_, after_min_rads_);
        have_ic_ = true;
        fc_min_rads_ = w, fc_min_t_s_ = t_s;
        phase_ = Phase::before_peak;
      }
      break;
  }
  return out;
}

}  // namespace physiod::phase
