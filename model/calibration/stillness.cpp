// Still-moment detection (see stillness.h for the tests, their thresholds and the hold).
#include "model/calibration/stillness.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "model/common/units.h"

namespace physiod::calibration {
namespace {

constexpr double kTimeSlackS = 1e-9;

// The largest per-axis population SD of the vectors picked by `get`, over |their mean|.
template <class Get>
double dispersion(const std::deque<RawSample>& w, const Get& get, Eigen::Vector3d& mean) {
  mean.setZero();
  for (const RawSample& s : w) mean += get(s);
  mean /= static_cast<double>(w.size());
  Eigen::Vector3d var = Eigen::Vector3d::Zero();
  for (const RawSample& s : w) var += (get(s) - mean).cwiseAbs2();
  var /= static_cast<double>(w.size());
  const double norm = mean.norm();
  return norm > 0.0 ? std::sqrt(var.maxCoeff()) / norm : std::numeric_limits<double>::infinity();
}

}  // namespace

bool is_finite(const RawSample& s) {
  return std::isfinite(s.t_s) && s.accel.allFinite() && s.mag.allFinite() && (!s.has_gyro || s.gyro.allFinite());
}

StillnessMonitor::StillnessMonitor(const StillnessOptions& options) : options_(options) {}

void StillnessMonitor::restart() {
  window_.clear();
  holding_ = false;
  hold_n_ = 0;
  sum_accel_.setZero();
  sum_mag_.setZero();
  sum_gyro_.setZero();
  last_ = StillnessReport{};
}

Observation StillnessMonitor::hold_observation() const {
  Observation o;
  if (!holding_ || hold_n_ == 0) return o;
  o.accel = sum_accel_ / hold_n_;
  o.mag = sum_mag_ / hold_n_;
  o.gyro = sum_gyro_ / hold_n_;
  return o;
}

StillnessReport StillnessMonitor::feed(const RawSample& s) {
  if (!is_finite(s)) {
    StillnessReport r = last_;
    r.sample_used = false;
    return r;
  }
  if (!window_.empty() && (s.t_s < window_.back().t_s || s.t_s - window_.back().t_s > options_.max_gap_s)) restart();
  if (window_.empty()) first_t_s_ = s.t_s;
  window_.push_back(s);
  // The window spans window_s inclusive (a slack of 1 ns against rounding in the times).
  while (window_.front().t_s < s.t_s - options_.window_s - kTimeSlackS) window_.pop_front();

  StillnessReport r;
  r.sample_used = true;
  r.window_full = s.t_s - first_t_s_ >= options_.window_s - kTimeSlackS;
  Eigen::Vector3d mean_accel, mean_mag, mean_gyro = Eigen::Vector3d::Zero();
  r.accel_dispersion = dispersion(window_, [](const RawSample& x) { return x.accel; }, mean_accel);
  r.mag_dispersion = dispersion(window_, [](const RawSample& x) { return x.mag; }, mean_mag);
  const bool gyro = std::all_of(window_.begin(), window_.end(), [](const RawSample& x) { return x.has_gyro; });
  if (gyro) {
    double sq = 0.0;
    for (const RawSample& x : window_) {
      sq += x.gyro.squaredNorm();
      mean_gyro += x.gyro;
    }
    r.gyro_rms_rps = std::sqrt(sq / static_cast<double>(window_.size()));
    mean_gyro /= static_cast<double>(window_.size());
  }
  r.still = r.window_full && r.accel_dispersion <= options_.max_accel_dispersion &&
            (options_.max_mag_dispersion <= 0.0 || r.mag_dispersion <= options_.max_mag_dispersion) &&
            (!gyro || r.gyro_rms_rps <= options_.max_gyro_rms_rps);

  if (r.still && !holding_) {
    // The hold starts with the whole window: its samples were still as well.
    holding_ = true;
    hold_start_s_ = window_.front().t_s;
    hold_n_ = 0;
    sum_accel_.setZero();
    sum_mag_.setZero();
    sum_gyro_.setZero();
    for (const RawSample& x : window_) {
      sum_accel_ += x.accel;
      sum_mag_ += x.mag;
      if (x.has_gyro) sum_gyro_ += x.gyro;
      ++hold_n_;
    }
  } else if (r.still) {
    sum_accel_ += s.accel;
    sum_mag_ += s.mag;
    if (s.has_gyro) sum_gyro_ += s.gyro;
    ++hold_n_;
  } else {
    holding_ = false;
    hold_n_ = 0;
  }
  if (holding_) {
    r.held_s = s.t_s - hold_start_s_;
    r.hold_progress = options_.hold_s > 0.0 ? std::min(1.0, (r.held_s + kTimeSlackS) / options_.hold_s) : 1.0;
    r.hold_samples = hold_n_;
    r.mean_accel = sum_accel_ / hold_n_;
    r.mean_mag = sum_mag_ / hold_n_;
    r.mean_gyro = sum_gyro_ / hold_n_;
  } else {
    r.mean_accel = mean_accel;
    r.mean_mag = mean_mag;
    r.mean_gyro = mean_gyro;
  }
  last_ = r;
  return r;
}

std::vector<StillSegment> find_still_segments(std::span<const RawSample> samples, const StillnessOptions& options) {
  std::vector<StillSegment> out;
  StillnessMonitor monitor(options);
  StillSegment current;
  bool open = false;
  const double merge_cos = std::cos(options.merge_angle_deg * kRadPerDeg);
  const auto close = [&]() {
    if (!open) return;
    open = false;
    if (current.t_end_s - current.t_start_s < options.hold_s - kTimeSlackS) return;
    if (!out.empty()) {
      StillSegment& prev = out.back();
      if (prev.observation.accel.normalized().dot(current.observation.accel.normalized()) >= merge_cos) {
        const double a = prev.samples, b = current.samples;
        prev.observation.accel = (a * prev.observation.accel + b * current.observation.accel) / (a + b);
        prev.observation.mag = (a * prev.observation.mag + b * current.observation.mag) / (a + b);
        prev.observation.gyro = (a * prev.observation.gyro + b * current.observation.gyro) / (a + b);
        prev.samples += current.samples;
        prev.merged += 1;
        prev.t_end_s = current.t_end_s;
        return;
      }
    }
    out.push_back(current);
  };
  for (const RawSample& s : samples) {
    const StillnessReport r = monitor.feed(s);
    if (!r.sample_used) continue;
    // A hold ends when the window stops being still (after a gap it is not full yet).
    if (open && !r.still) close();
    if (r.still) {
      open = true;
      current.t_start_s = monitor.hold_start_s();
      current.t_end_s = s.t_s;
      current.samples = r.hold_samples;
      current.merged = 1;
      current.observation = monitor.hold_observation();
    }
  }
  close();
  return out;
}

std::vector<Observation> find_still_moments(std::span<const RawSample> samples, const StillnessOptions& options) {
  std::vector<Observation> out;
  for (const StillSegment& s : find_still_segments(samples, options)) out.push_back(s.observation);
  return out;
}

}  // namespace physiod::calibration
