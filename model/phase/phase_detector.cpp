// The stair phase detector: stance test, strapdown swing integration with ZUPT and linear
// de-drifting, stride classes and the phase with hysteresis (phase_detector.h).
#include "model/phase/phase_detector.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace physiod::phase {

std::string_view to_string(DetectorState s) {
  switch (s) {
    case DetectorState::initialising: return "initialising";
    case DetectorState::stance: return "stance";
    case DetectorState::swing: return "swing";
  }
  return "?";
}

std::string_view to_string(FeedStatus s) {
  switch (s) {
    case FeedStatus::used: return "used";
    case FeedStatus::refused: return "refused";
  }
  return "?";
}

namespace {

bool positive(double v) { return v > 0 && std::isfinite(v); }

bool finite(const ImuSample& s) {
  return std::isfinite(s.t_s) && s.accel_mps2.allFinite() && s.gyro_rads.allFinite();
}

// The attitude advanced by the body-frame rotation of rate w over dt (exp(w dt / 2)).
void rotate_body(Eigen::Quaterniond& q, const Eigen::Vector3d& w_rads, double dt_s) {
  const double angle = w_rads.norm() * dt_s;
  if (angle > 0.0) {
    q = q * Eigen::Quaterniond(Eigen::AngleAxisd(angle, w_rads.normalized()));
    q.normalize();
  }
}

// The smallest rotation taking the direction of f to +z (roll and pitch from gravity).
Eigen::Quaterniond tilt_to_up(const Eigen::Vector3d& f) {
  const Eigen::Vector3d u = f.normalized();
  const Eigen::Vector3d axis = u.cross(Eigen::Vector3d::UnitZ());
  const double sin_angle = axis.norm();
  if (sin_angle < 1e-12)
    return u.z() > 0 ? Eigen::Quaterniond::Identity() : Eigen::Quaterniond(Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX()));
  return Eigen::Quaterniond(Eigen::AngleAxisd(std::atan2(sin_angle, u.z()), axis / sin_angle));
}

}  // namespace

std::string validate(const PhaseDetectorOptions& o) {
  if (!(o.rate_hz >= 1.0 && std::isfinite(o.rate_hz))) return "rate_hz must be at least 1 and finite";
  if (!positive(o.gravity_mps2)) return "gravity_mps2 must be positive";
  if (!positive(o.window_s)) return "window_s must be positive";
  if (!positive(o.gyro_threshold_rads)) return "gyro_threshold_rads must be positive";
  if (!positive(o.accel_tolerance_mps2)) return "accel_tolerance_mps2 must be positive";
  if (!(o.min_stance_s >= o.window_s && std::isfinite(o.min_stance_s))) return "min_stance_s must be at least window_s";
  if (!(o.min_swing_s >= 0.0 && std::isfinite(o.min_swing_s))) return "min_swing_s must be >= 0";
  if (!(positive(o.max_swing_s) && o.max_swing_s > o.min_swing_s)) return "max_swing_s must exceed min_swing_s";
  if (!(o.min_stride_s >= 0.0 && std::isfinite(o.min_stride_s))) return "min_stride_s must be >= 0";
  if (!positive(o.max_gap_s)) return "max_gap_s must be positive";
  if (!positive(o.tilt_time_constant_s)) return "tilt_time_constant_s must be positive";
  if (!positive(o.class_threshold_m)) return "class_threshold_m must be positive";
  if (!positive(o.standing_after_s)) return "standing_after_s must be positive";
  if (o.strides_to_change < 1) return "strides_to_change must be at least 1";
  if (o.confidence_strides < 1) return "confidence_strides must be at least 1";
  return {};
}

PhaseDetectorCreated PhaseDetector::create(const PhaseDetectorOptions& options) {
  PhaseDetectorCreated r;
  r.message = validate(options);
  if (r.message.empty()) r.detector = PhaseDetector(options);
  return r;
}

PhaseDetector::PhaseDetector(const PhaseDetectorOptions& o) : options_(o) {
  window_n_ = std::max(1, static_cast<int>(std::lround(o.window_s * o.rate_hz)));
  // The window's own samples count towards min_stance_s.
  confirm_n_ = std::max(1, static_cast<int>(std::lround((o.min_stance_s - o.window_s) * o.rate_hz)) + 1);
}

double PhaseDetector::phase_confidence() const {
  if (phase_ == ExercisePhase::rest) return 1.0;
  if (recent_.empty()) return 0.0;
  const auto agree = std::count_if(recent_.begin(), recent_.end(), [&](StrideClass c) { return phase_of(c) == phase_; });
  return static_cast<double>(agree) / static_cast<double>(recent_.size());
}

bool PhaseDetector::passes(const ImuSample& s) const {
  return s.gyro_rads.norm() < options_.gyro_threshold_rads &&
         std::abs(s.accel_mps2.norm() - options_.gravity_mps2) < options_.accel_tolerance_mps2;
}

FeedResult PhaseDetector::feed(const ImuSample& s) {
  ++counters_.samples_fed;
  FeedResult r;
  if (!finite(s) || (have_previous_ && !(s.t_s > previous_.t_s))) {
    ++counters_.samples_refused;
    r.status = FeedStatus::refused;
    return r;
  }
  double dt = have_previous_ ? s.t_s - previous_.t_s : 0.0;
  if (dt > options_.max_gap_s) {
    // Samples were lost: the integration cannot bridge them; start again from a stance.
    ++counters_.gaps;
    if (state_ == DetectorState::swing) ++counters_.strides_discarded;
    state_ = DetectorState::initialising;
    passes_.clear();
    times_.clear();
    passing_ = 0;
    flagged_run_ = 0;
    dt = 0.0;
  }

  // The stance window.
  const bool pass = passes(s);
  passes_.push_back(pass);
  times_.push_back(s.t_s);
  passing_ += pass ? 1 : 0;
  if (static_cast<int>(passes_.size()) > window_n_) {
    passing_ -= passes_.front() ? 1 : 0;
    passes_.pop_front();
    times_.pop_front();
  }
  const bool still = static_cast<int>(passes_.size()) == window_n_ && passing_ == window_n_;
  if (still) {
    if (flagged_run_ == 0) accel_run_sum_.setZero();
    ++flagged_run_;
    accel_run_sum_ += s.accel_mps2;
  } else {
    flagged_run_ = 0;
  }

  switch (state_) {
    case DetectorState::initialising:
      if (still && flagged_run_ >= confirm_n_) {
        // Roll and pitch in full from the mean specific force of the still run; yaw 0.
        q_ = tilt_to_up(accel_run_sum_);
        f_nav_prev_ = q_ * s.accel_mps2;
        v_.setZero();
        p_ = p_stance_;
        stance_start_s_ = times_.front();
        state_ = DetectorState::stance;
        ++counters_.stances;
      }
      break;
    case DetectorState::stance:
      if (still) {
        stance_step(s, dt);
      } else {
        swing_start_s_ = previous_.t_s;
        state_ = DetectorState::swing;
        swing_step(s, dt);
      }
      break;
    case DetectorState::swing:
      swing_step(s, dt);
      if (still && flagged_run_ == 1) {
        // The candidate stance began with the window's first sample; the state is taken here.
        candidate_t_s_ = times_.front();
        candidate_flag_t_s_ = s.t_s;
        candidate_p_ = p_;
        candidate_v_ = v_;
      }
      if (still && flagged_run_ >= confirm_n_) {
        state_ = DetectorState::stance;
        if (auto e = end_swing()) {
          r.stride = e;
          r.change = classify(*e, s.t_s);
        }
      }
      break;
  }

  if (!r.change && phase_ != ExercisePhase::rest && last_stride_end_s_ &&
      s.t_s - *last_stride_end_s_ >= options_.standing_after_s) {
    run_length_ = 0;
    r.change = change_to(ExercisePhase::rest, s.t_s, *last_stride_end_s_);
  }
  previous_ = s;
  have_previous_ = true;
  return r;
}

void PhaseDetector::stance_step(const ImuSample& s, double dt_s) {
  rotate_body(q_, 0.5 * (previous_.gyro_rads + s.gyro_rads), dt_s);
  // Gravity pull: rotate (in the navigation frame) the measured specific force towards +z
  // by the fraction dt / tau of the angle between them.
  const Eigen::Vector3d f = (q_ * s.accel_mps2).normalized();
  const Eigen::Vector3d axis = f.cross(Eigen::Vector3d::UnitZ());
  const double sin_angle = axis.norm();
  if (sin_angle > 1e-12) {
    const double angle = std::atan2(sin_angle, f.z());
    const double k = std::min(1.0, dt_s / options_.tilt_time_constant_s);
    q_ = Eigen::Quaterniond(Eigen::AngleAxisd(k * angle, axis / sin_angle)) * q_;
    q_.normalize();
  }
  f_nav_prev_ = q_ * s.accel_mps2;
  v_.setZero();
  p_ = p_stance_;
}

void PhaseDetector::swing_step(const ImuSample& s, double dt_s) {
  rotate_body(q_, 0.5 * (previous_.gyro_rads + s.gyro_rads), dt_s);
  const Eigen::Vector3d f_nav = q_ * s.accel_mps2;
  const Eigen::Vector3d a = 0.5 * (f_nav_prev_ + f_nav) - Eigen::Vector3d(0.0, 0.0, options_.gravity_mps2);
  const Eigen::Vector3d v_next = v_ + a * dt_s;
  p_ += 0.5 * (v_ + v_next) * dt_s;
  v_ = v_next;
  f_nav_prev_ = f_nav;
}

std::optional<StrideEvent> PhaseDetector::end_swing() {
  const double swing_s = candidate_t_s_ - swing_start_s_;
  if (swing_s < options_.min_swing_s) {
    // Bridged: the stance before goes on, its position and start kept.
    ++counters_.swings_bridged;
    v_.setZero();
    p_ = p_stance_;
    return std::nullopt;
  }
  ++counters_.stances;
  const double stride_s = candidate_t_s_ - stance_start_s_;
  stance_start_s_ = candidate_t_s_;
  // Linear velocity drift from 0 at the swing start to candidate_v_ at the capture: its
  // integral, candidate_v_ T / 2, comes off the position (Foxlin 2005; x-io de-drifting).
  const double T = candidate_flag_t_s_ - swing_start_s_;
  const Eigen::Vector3d d = candidate_p_ - 0.5 * T * candidate_v_ - p_stance_;
  p_stance_ += d;
  p_ = p_stance_;
  v_.setZero();
  if (swing_s > options_.max_swing_s || stride_s < options_.min_stride_s) {
    ++counters_.strides_discarded;
    return std::nullopt;
  }
  StrideEvent e;
  e.t_start_s = swing_start_s_;
  e.t_end_s = candidate_t_s_;
  e.dz_m = d.z();
  e.length_m = std::hypot(d.x(), d.y());
  const double thr = options_.class_threshold_m;
  if (e.dz_m > thr) {
    e.stride_class = StrideClass::ascent;
    e.margin_m = e.dz_m - thr;
  } else if (e.dz_m < -thr) {
    e.stride_class = StrideClass::descent;
    e.margin_m = -thr - e.dz_m;
  } else {
    e.stride_class = StrideClass::level;
    e.margin_m = thr - std::abs(e.dz_m);
  }
  ++counters_.strides;
  return e;
}

std::optional<PhaseChange> PhaseDetector::classify(const StrideEvent& e, double t_s) {
  last_stride_end_s_ = e.t_end_s;
  recent_.push_back(e.stride_class);
  while (static_cast<int>(recent_.size()) > options_.confidence_strides) recent_.pop_front();
  if (run_length_ > 0 && e.stride_class == run_class_) {
    ++run_length_;
  } else {
    run_class_ = e.stride_class;
    run_length_ = 1;
    run_start_s_ = e.t_start_s;
  }
  const ExercisePhase target = phase_of(run_class_);
  if (target != phase_ && run_length_ >= options_.strides_to_change) return change_to(target, t_s, run_start_s_);
  return std::nullopt;
}

std::optional<PhaseChange> PhaseDetector::change_to(ExercisePhase p, double t_s, double t_start_s) {
  PhaseChange c;
  c.t_s = t_s;
  c.t_start_s = t_start_s;
  c.from = phase_;
  c.to = p;
  phase_ = p;
  c.confidence = phase_confidence();
  ++counters_.phase_changes;
  return c;
}

PhaseTrack detect_phases(const std::vector<ImuSample>& samples, const PhaseDetectorOptions& options) {
  PhaseTrack track;
  auto created = PhaseDetector::create(options);
  if (!created.detector) {
    track.message = created.message;
    return track;
  }
  if (samples.empty()) {
    track.message = "no samples";
    return track;
  }
  PhaseDetector& d = *created.detector;
  for (const ImuSample& s : samples) {
    const FeedResult r = d.feed(s);
    if (r.stride) track.strides.push_back(*r.stride);
    if (r.change) track.changes.push_back(*r.change);
  }
  track.counters = d.counters();
  const double t_first = samples.front().t_s, t_last = samples.back().t_s;
  std::vector<PhaseSegment> raw{{t_first, t_last, ExercisePhase::rest}};
  for (const PhaseChange& c : track.changes) {
    const double cut = std::clamp(c.t_start_s, raw.back().t_start_s, t_last);
    raw.back().t_end_s = cut;
    raw.push_back({cut, t_last, c.to});
  }
  for (const PhaseSegment& s : raw) {
    if (!(s.t_end_s > s.t_start_s) && raw.size() > 1) continue;
    if (!track.segments.empty() && track.segments.back().phase == s.phase) {
      track.segments.back().t_end_s = s.t_end_s;
    } else {
      track.segments.push_back(s);
    }
  }
  track.ok = true;
  return track;
}

}  // namespace physiod::phase
