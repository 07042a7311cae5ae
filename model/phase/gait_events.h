// Gait events from the angular rate about the leg's main rotation axis, for a sensor on
// the shank (issue 16), streaming: mid-swing peak, initial contact (heel strike) and final
// contact (toe-off), as the shank-gyroscope literature finds them (Aminian, Najafi, Bula,
// Leyvraz and Robert 2002, "Spatio-temporal parameters of gait measured by an ambulatory
// system using miniature gyroscopes", J Biomech 35(5): 689-699; Salarian et al. 2004,
// "Gait assessment in Parkinson's disease: toward an ambulatory system for long-term
// monitoring", IEEE TBME 51(8): 1434-1443):
//  - mid-swing (MS): the large positive peak of the sagittal rate w, when the shank swings
//    forward; a peak counts when w rises above peak_threshold and is confirmed once w has
//    fallen to peak_confirm_share of it. The threshold adapts to the walking speed: the
//    larger of min_peak_rads and peak_share x the median of the last peaks (slow walking
//    peaks at ~2.6-3.5 rad/s, brisk at 5-6: Aminian et al.'s 150-350 deg/s).
//  - initial contact (IC): the first minimum of w after MS (the shank stops and turns
//    back as the heel lands), confirmed once w has risen min_rise_rads above it or
//    max_ic_after_ms_s has passed.
//  - final contact (FC): the minimum of w between the stance's IC and the next MS (the
//    shank's backward turn at push-off), dated when that MS is confirmed.
// A stance is IC to the next FC; a swing FC to IC. The signs follow the axis of
// leg_axis.h (positive: the mid-swing turn). Times in s, rates in rad/s; the sample rate
// does not enter (every threshold is in seconds or rad/s).
// Pure: the standard library only.
#pragma once

#include <array>
#include <optional>

namespace physiod::phase {

struct GaitEventOptions {
  double min_peak_rads = 1.5;        // half the slowest walk's mid-swing peak
  double peak_share = 0.5;           // of the median of the recent peaks
  double peak_confirm_share = 0.8;   // w down to this share of the peak confirms it
  double min_rise_rads = 0.3;        // above the minimum after MS: IC confirmed
  double max_ic_after_ms_s = 0.35;   // IC follows MS by 0.1-0.3 s (half a swing)
  double min_stride_s = 0.6;         // MS to MS at the briskest cadence (~100 strides/min)
};

enum class GaitEventKind { mid_swing, initial_contact, final_contact };

struct GaitEvent {
  GaitEventKind kind = GaitEventKind::mid_swing;
  double t_s = 0.0;       // when it happened (it is reported later, once confirmed)
  double rate_rads = 0.0;  // w there
};

// At most two events come out of one sample (an FC dated back, then the MS that dates it).
struct GaitEventsOut {
  std::array<GaitEvent, 2> events{};
  int count = 0;
};

class GaitEventDetector {
 public:
  explicit GaitEventDetector(const GaitEventOptions& o) : options_(o) {}
  GaitEventsOut feed(double t_s, double w_rads);

 private:
  double threshold() const;
  GaitEventOptions options_;
  enum class Phase { before_peak, in_peak, after_peak } phase_ = Phase::before_peak;
  double peak_rads_ = 0.0, peak_t_s_ = 0.0;
  double last_ms_t_s_ = -1e9;
  double after_min_rads_ = 0.0, after_min_t_s_ = 0.0;
  bool have_ic_ = false;
  double fc_min_rads_ = 0.0, fc_min_t_s_ = 0.0;  // the least w since the last IC
  std::array<double, 5> recent_peaks_{};
  int peaks_seen_ = 0;
};

}  // namespace physiod::phase
