// The session pipeline's merge of its inputs into one time order. The IMU samples (each
// stamped at its data-ready edge) and the breaths (stamped when their last byte arrived)
// reach the pipeline from two threads, each lane in its own order but not in order with
// the other: an item is released only once the clock has passed its time by a fixed
// watermark, so that the stages behind (the protocol controller above all) never see
// time go back. An item later than the watermark (a thread stalled longer than that) is
// released at once with the time of the last release, and counted.
// Single-threaded (the pipeline's thread).
#pragma once

#include <algorithm>
#include <cstdint>
#include <deque>
#include <variant>

#include "daemon/session/session_input.h"

namespace physiod::daemon::session {

struct MergedInput {
  using Item = std::variant<drivers::imu::ImuSample, signal::BreathRecord, DeviceStatusInput, SessionControl>;
  std::int64_t t_ns = 0;  // CLOCK_MONOTONIC; never less than the previous release's
  Item item;
};

class TimeMerge {
 public:
  explicit TimeMerge(std::int64_t watermark_ns) : watermark_ns_(watermark_ns) {}

  void add(SessionInput input);

  // Calls f(const MergedInput&) for every item at or before now_ns - watermark, in time
  // order (ties: IMU, breath, status, session control). release_all() empties the merge.
  template <class F>
  void release(std::int64_t now_ns, F&& f) {
    release_until(now_ns - watermark_ns_, f);
  }
  template <class F>
  void release_all(F&& f) {
    release_until(INT64_MAX, f);
  }

  std::uint64_t late_items() const { return late_; }
  std::int64_t watermark_ns() const { return watermark_ns_; }

 private:
  template <class F>
  void release_until(std::int64_t limit_ns, F& f) {
    for (;;) {
      const std::int64_t ti = imu_.empty() ? INT64_MAX : imu_.front().t_ns;
      const std::int64_t tb = breaths_.empty() ? INT64_MAX : breaths_.front().received_ns;
      const std::int64_t tst = statuses_.empty() ? INT64_MAX : statuses_.front().t_ns;
      const std::int64_t tc = controls_.empty() ? INT64_MAX : controls_.front().t_ns;
      const std::int64_t t = std::min({ti, tb, tst, tc});
      if (t == INT64_MAX || t > limit_ns) return;
      MergedInput m;
      m.t_ns = t < last_ns_ ? last_ns_ : t;
      if (ti == t) {
        m.item = std::move(imu_.front());
        imu_.pop_front();
      } else if (tb == t) {
        m.item = std::move(breaths_.front());
        breaths_.pop_front();
      } else if (tst == t) {
        m.item = std::move(statuses_.front());
        statuses_.pop_front();
      } else {
        m.item = std::move(controls_.front());
        controls_.pop_front();
      }
      last_ns_ = m.t_ns;
      f(static_cast<const MergedInput&>(m));
    }
  }
  void note(std::int64_t t_ns) {
    if (t_ns < last_ns_) ++late_;
  }

  const std::int64_t watermark_ns_;
  std::deque<drivers::imu::ImuSample> imu_;
  std::deque<signal::BreathRecord> breaths_;
  std::deque<DeviceStatusInput> statuses_;
  std::deque<SessionControl> controls_;
  std::int64_t last_ns_ = INT64_MIN;
  std::uint64_t late_ = 0;
};

}  // namespace physiod::daemon::session
