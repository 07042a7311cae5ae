// The stair phase detector: stance test, strapdown swing integration with ZUPT and linear
// de-drifting, stride classes and the phase with hysteresis (phase_detector.h).
#include "model/phase/phase_detector.h"

#include <algorithm>
#include <cmath>
#include <limits>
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

// The attitude advanced over one sample interval by the body rotation vector of two rate
// samples w0, w1 taken as linear in time: phi = (w0 + w1) dt / 2 + (w0 x w1) dt^2 / 12, the
// Bortz equation's first noncommutativity (coning) term integrated over the interval
// (Savage 1998, "Strapdown inertial navigation integration algorithm design, part 1",
// J. Guidance 21(1), section on the attitude update; Titterton and Weston 2004, ch. 11).
// At 40 Hz a foot turns up to ~0.25 rad per sample in the swing, where the term matters.
void rotate_body(Eigen::Quaterniond& q, const Eigen::Vector3d& w0_rads, const Eigen::Vector3d& w1_rads, double dt_s) {
  const Eigen::Vector3d phi = 0.5 * (w0_rads + w1_rads) * dt_s + (dt_s * dt_s / 12.0) * w0_rads.cross(w1_rads);
  const double angle = phi.norm();
  if (angle > 0.0) {
    q = q * Eigen::Quaterniond(Eigen::AngleAxisd(angle, phi / angle));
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
  if (!(o.rate_hz >= kMinRateHz && std::isfinite(o.rate_hz)))
    return "rate_hz must be at least 40 Hz and finite: below it the 50 ms stance window is under two samples and "
           "a swinging foot turns over 0.25 rad between samples, too coarse for the stride height";
  if (!positive(o.gravity_mps2)) return "gravity_mps2 must be positive";
  if (!positive(o.window_s)) return "window_s must be positive";
  if (!positive(o.gyro_threshold_rads)) return "gyro_threshold_rads must be positive";
  if (!positive(o.accel_tolerance_mps2)) return "accel_tolerance_mps2 must be positive";
  if (!(o.min_stance_s >= o.window_s && std::isfinite(o.min_stance_s))) return "min_stance_s must be at least window_s";
  if (!(o.min_swing_s >= 0.0 && std::isfinite(o.min_swing_s))) return "min_swing_s must be >= 0";
  if (!(positive(o.max_swing_s) && o.max_swing_s > o.min_swing_s)) return "max_swing_s must exceed min_swing_s";
  if (!(o.min_stride_s >= 0.0 && std::isfinite(o.min_stride_s))) return "min_stride_s must be >= 0";
  if (!positive(o.max_gap_s)) return "max_gap_s must be positive";
  if (!positive(o.gyro_full_scale_rads)) return "gyro_full_scale_rads must be positive";
  if (o.mount != Mount::automatic && o.mount != Mount::foot && o.mount != Mount::shank) return "mount is not a mount";
  if (!positive(o.zupt_search_s)) return "zupt_search_s must be positive";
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

namespace {
LegAxisOptions axis_options(const PhaseDetectorOptions& o) {
  LegAxisOptions a;
  a.gravity_mps2 = o.gravity_mps2;
  return a;
}
}  // namespace

PhaseDetector::PhaseDetector(const PhaseDetectorOptions& o)
    : options_(o), axis_search_(axis_options(o)), events_(GaitEventOptions{}) {
  window_n_ = std::max(1, static_cast<int>(std::lround(o.window_s * o.rate_hz)));
  // The window's own samples count towards min_stance_s.
  confirm_n_ = std::max(1, static_cast<int>(std::lround((o.min_stance_s - o.window_s) * o.rate_hz)) + 1);
}

Mount PhaseDetector::mount() const {
  return options_.mount != Mount::automatic ? options_.mount : found_mount();
}

Mount PhaseDetector::found_mount() const {
  const Mount m = classify_mount(std::vector<double>(stance_rates_.begin(), stance_rates_.end()));
  if (m != Mount::automatic) return m;
  // A leg that swings stride after stride and is never still: a shank (issue 16: on real
  // shank recordings the stillness test finds few of the strides).
  return swings_without_stance_ >= kSwingsForShank ? Mount::shank : Mount::automatic;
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

double PhaseDetector::stillness(const ImuSample& s) const {
  const double w = s.gyro_rads.norm() / options_.gyro_threshold_rads;
  const double a = (s.accel_mps2.norm() - options_.gravity_mps2) / options_.accel_tolerance_mps2;
  return w * w + a * a;
}

FeedResult PhaseDetector::feed(const ImuSample& s) {
  ++counters_.samples_fed;
  FeedResult r;
  if (!finite(s) || (have_previous_ && !(s.t_s > previous_.t_s))) {
    ++counters_.samples_refused;
    r.status = FeedStatus::refused;
    return r;
  }
  // A clipped rate is not the leg's: it is kept out of the axis search (one knock to the
  // rail outweighs seconds of swings in the second moment).
  if (s.gyro_rads.cwiseAbs().maxCoeff() >= kSaturationShare * options_.gyro_full_scale_rads) {
    ++counters_.gyro_saturated_samples;
    last_saturated_t_s_ = s.t_s;
  } else {
    axis_search_.feed(s);
  }
  double dt = have_previous_ ? s.t_s - previous_.t_s : 0.0;
  if (dt > options_.max_gap_s) {
    // Samples were lost: the integration cannot bridge them; start again from a stance.
    ++counters_.gaps;
    if (state_ == DetectorState::swing || pending_) ++counters_.strides_discarded;
    pending_.reset();
    state_ = DetectorState::initialising;
    passes_.clear();
    times_.clear();
    stillness_.clear();
    accel_window_.clear();
    rates_.clear();
    rate_sum_ = 0.0;
    accel_window_sum_.setZero();
    passing_ = 0;
    stillness_sum_ = 0.0;
    flagged_run_ = 0;
    dt = 0.0;
  }

  // The stance window: pass flags, times and stillness statistics of the last window_n_ samples.
  const bool pass = passes(s);
  const double stat = stillness(s);
  passes_.push_back(pass);
  times_.push_back(s.t_s);
  stillness_.push_back(stat);
  accel_window_.push_back(s.accel_mps2);
  rates_.push_back(s.gyro_rads.norm());
  rate_sum_ += rates_.back();
  passing_ += pass ? 1 : 0;
  stillness_sum_ += stat;
  accel_window_sum_ += s.accel_mps2;
  if (static_cast<int>(passes_.size()) > window_n_) {
    passing_ -= passes_.front() ? 1 : 0;
    stillness_sum_ -= stillness_.front();
    accel_window_sum_ -= accel_window_.front();
    accel_window_.pop_front();
    rate_sum_ -= rates_.front();
    rates_.pop_front();
    passes_.pop_front();
    times_.pop_front();
    stillness_.pop_front();
  }
  const bool still = static_cast<int>(passes_.size()) == window_n_ && passing_ == window_n_;
  if (still) {
    if (flagged_run_ == 0) accel_run_sum_.setZero();
    ++flagged_run_;
    accel_run_sum_ += s.accel_mps2;
  } else {
    flagged_run_ = 0;
  }

  if (state_ == DetectorState::initialising) {
    if (still && flagged_run_ >= confirm_n_) {
      // Roll and pitch in full from the mean specific force of the still run; yaw 0.
      q_ = tilt_to_up(accel_run_sum_);
      f_nav_prev_ = q_ * s.accel_mps2;
      v_.setZero();
      p_ = p_anchor_;
      t_anchor_s_ = s.t_s;
      stance_start_s_ = times_.front();
      start_search(s.t_s);
      state_ = DetectorState::stance;
      ++counters_.stances;
    }
  } else {
    integrate(s, dt);
    // The gait events run whenever the axis is known: they segment a shank's strides, and
    // on the stillness path they count the swings that found no still stance.
    std::optional<GaitEventsOut> ev;
    if (refresh_axis()) ev = events_.feed(s.t_s, s.gyro_rads.dot(*axis_));
    if (ev && mount() == Mount::shank) {
      shank_step(s, *ev, r);
    } else {
      if (ev)
        for (int k = 0; k < ev->count; ++k)
          swings_without_stance_ += ev->events[static_cast<std::size_t>(k)].kind == GaitEventKind::mid_swing ? 1 : 0;
      foot_step(s, still, r);
      if (r.stride) swings_without_stance_ = 0;
    }
    if (r.stride) r.change = classify(*r.stride, s.t_s);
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

void PhaseDetector::start_search(double t_s) {
  search_start_s_ = t_s;
  best_stat_ = std::numeric_limits<double>::infinity();
  least_rate_rads_ = std::numeric_limits<double>::infinity();
}

void PhaseDetector::integrate(const ImuSample& s, double dt_s) {
  rotate_body(q_, previous_.gyro_rads, s.gyro_rads, dt_s);
  const Eigen::Vector3d f_nav = q_ * s.accel_mps2;
  const Eigen::Vector3d a = 0.5 * (f_nav_prev_ + f_nav) - Eigen::Vector3d(0.0, 0.0, options_.gravity_mps2);
  const Eigen::Vector3d v_next = v_ + a * dt_s;
  p_ += 0.5 * (v_ + v_next) * dt_s;
  v_ = v_next;
  // The tilt error's accumulators (see anchor()): W = the integral of the weight w, S1 =
  // the integral of W f_nav, S2 = the integral of S1, trapezoid rule. The weight is |gyro|:
  // the attitude error is taken to grow with the angle turned, not with time, because what
  // builds it up over one stride is proportional to the rotation (scale factor and axis
  // misalignment, of the order of 1 % on MEMS gyros; the sampling of a rate that changes
  // within the interval), while a MEMS gyro's bias adds little over a second (x-io's at rest:
  // 0.003 rad/s, 0.2 degrees a stride). With time as the weight instead, the x-io long walk
  // decimated to 40 Hz gave one level stride as an ascent; with |gyro| none.
  const double w = s.gyro_rads.norm();
  const double weight_next = weight_ + w * dt_s;
  const Eigen::Vector3d s1_next = s1_ + 0.5 * (weight_ * f_nav_prev_ + weight_next * f_nav) * dt_s;
  s2_ += 0.5 * (s1_ + s1_next) * dt_s;
  s1_ = s1_next;
  weight_ = weight_next;
  f_nav_prev_ = f_nav;
}

void PhaseDetector::end_swing() {
  const double swing_s = candidate_t_s_ - swing_start_s_;
  if (swing_s < options_.min_swing_s) {
    // Bridged: the stance before goes on (its start kept); the search restarted with the run.
    ++counters_.swings_bridged;
    return;
  }
  ++counters_.stances;
  Pending p;
  p.t_start_s = swing_start_s_;
  p.t_end_s = candidate_t_s_;
  p.discard = swing_s > options_.max_swing_s || candidate_t_s_ - stance_start_s_ < options_.min_stride_s;
  stance_start_s_ = candidate_t_s_;
  pending_ = p;
}

void PhaseDetector::consider_best(const ImuSample& s) {
  least_rate_rads_ = std::min(least_rate_rads_, rate_sum_ / static_cast<double>(window_n_));
  const double mean_stat = stillness_sum_ / static_cast<double>(window_n_);
  if (mean_stat < best_stat_) {
    best_stat_ = mean_stat;
    best_t_s_ = s.t_s;
    best_p_ = p_;
    best_v_ = v_;
    best_q_ = q_;
    best_weight_ = weight_;
    best_s1_ = s1_;
    best_s2_ = s2_;
    best_f_body_ = accel_window_sum_ / static_cast<double>(window_n_);
  }
}

void PhaseDetector::foot_step(const ImuSample& s, bool still, FeedResult& r) {
  if (still) {
    // A new still run in a swing starts a new search for the stillest sample.
    if (state_ == DetectorState::swing && flagged_run_ == 1) {
      start_search(times_.front());
      candidate_t_s_ = times_.front();
    }
    consider_best(s);
  }
  if (state_ == DetectorState::stance) {
    if (!still) {
      if (std::isfinite(best_stat_)) r.stride = anchor(s.t_s);
      swing_start_s_ = previous_.t_s;
      state_ = DetectorState::swing;
    } else if (s.t_s - search_start_s_ >= options_.zupt_search_s) {
      r.stride = anchor(s.t_s);
      start_search(s.t_s);
    }
  } else if (still && flagged_run_ >= confirm_n_) {
    end_swing();
    state_ = DetectorState::stance;
  }
}

bool PhaseDetector::refresh_axis() {
  // The axis, refreshed every kAxisRefreshS (an eigen-decomposition: not every sample).
  if (!axis_ || !(previous_.t_s - axis_refreshed_s_ < kAxisRefreshS)) {
    const LegAxis leg = axis_search_.result();
    if (leg.active_samples > 0) axis_ = leg.axis;
    axis_refreshed_s_ = previous_.t_s;
  }
  return axis_.has_value();
}

void PhaseDetector::shank_step(const ImuSample& s, const GaitEventsOut& ev, FeedResult& r) {
  // Stance from the shank's gait events (gait_events.h): IC starts it, the stillest
  // sample of its first zupt_search_s is the anchor (the shank is never still: the
  // least-moving sample, by the same statistic as the foot's), FC (dated back at the next
  // mid-swing) starts the swing.
  for (int k = 0; k < ev.count; ++k) {
    const GaitEvent& e = ev.events[static_cast<std::size_t>(k)];
    if (e.kind == GaitEventKind::initial_contact) {
      if (state_ == DetectorState::swing) {
        candidate_t_s_ = e.t_s;
        end_swing();
      }
      state_ = DetectorState::stance;
      start_search(s.t_s);
      searching_ = true;
    } else if (state_ == DetectorState::stance) {
      // FC, or a mid-swing with no FC before it (the first after the switch from the
      // stillness test, or after a gap): the swing has begun.
      if (searching_ && std::isfinite(best_stat_)) r.stride = anchor(s.t_s);
      searching_ = false;
      swing_start_s_ = e.t_s;
      state_ = DetectorState::swing;
    }
  }
  if (state_ == DetectorState::stance && searching_) {
    consider_best(s);
    if (s.t_s - search_start_s_ >= options_.zupt_search_s) {
      r.stride = anchor(s.t_s);
      searching_ = false;
    }
  }
}

std::optional<StrideEvent> PhaseDetector::anchor(double t_now_s) {
  // Roll and pitch from gravity at the anchor: the navigation-frame rotation that takes the
  // window-mean specific force of the stillest window to +z; its rotation vector delta is
  // the tilt error the integration has built up since the last anchor.
  const Eigen::Quaterniond correction = tilt_to_up(best_q_ * best_f_body_);
  const Eigen::AngleAxisd correction_aa(correction);
  const Eigen::Vector3d delta = correction_aa.angle() * correction_aa.axis();
  // That tilt error grew during the stride, and it bent every specific force of it: to first
  // order the velocity error rate is delta(t) x f_nav(t) (the strapdown velocity error
  // equation, Titterton and Weston 2004, ch. 12). Taking delta(t) = delta W(t) / W_best
  // (W the accumulated weight, see integrate()), the errors at the stillest sample are
  // delta / W_best x S1 and delta / W_best x S2, and their vertical parts come off before
  // the zero-velocity update: a tilt error times the foot's horizontal acceleration (about
  // delta x the stride length once integrated twice: 3 degrees give 7 cm over 1.3 m) is not
  // linear in time, and the linear de-drifting below cannot remove it. The horizontal
  // parts are left to the de-drifting: they are mostly delta x g, linear in time already,
  // and on a shank (the simulator's ankle) the stillest window is not gravity alone, so the
  // measured delta is partly the shank's own acceleration (the length of a simulated level
  // stride fell from 1.26 to 1.04 m, true 1.30, with all three parts).
  const Eigen::Vector3d k = best_weight_ > 0.0 ? Eigen::Vector3d(delta / best_weight_) : Eigen::Vector3d::Zero();
  const auto vertical = [](const Eigen::Vector3d& x) { return Eigen::Vector3d(0.0, 0.0, x.z()); };
  const Eigen::Vector3d v_best = best_v_ + vertical(k.cross(best_s1_)), p_best = best_p_ + vertical(k.cross(best_s2_));
  const Eigen::Vector3d v_now = v_ + vertical(k.cross(s1_)), p_now = p_ + vertical(k.cross(s2_));
  // Zero velocity at the stillest sample: the velocity left there, v_best, is the rest of
  // the integration's error (biases). It is taken to have grown linearly from 0 at the last
  // anchor, so its integral, v_best T / 2, comes off the position (Foxlin 2005; x-io's
  // linear de-drifting); after the anchor that error is held at v_best.
  const double T = best_t_s_ - t_anchor_s_;
  const Eigen::Vector3d anchor_p = p_best - 0.5 * T * v_best;
  const Eigen::Vector3d d = anchor_p - p_anchor_;
  // The attitude of that sample and, being applied on the navigation side, every later
  // one propagated from it by the gyro. Only the stillest window is used: anywhere else
  // in a stance (heel strike, heel rise) the foot accelerates and the accelerometer is not
  // gravity alone.
  q_ = correction * q_;
  q_.normalize();
  f_nav_prev_ = correction * f_nav_prev_;
  p_ = anchor_p + (p_now - p_best) - (t_now_s - best_t_s_) * v_best;
  v_ = v_now - v_best;
  // The tilt error starts again from 0 (the samples since the stillest one: a still foot).
  weight_ = 0.0;
  s1_.setZero();
  s2_.setZero();
  p_anchor_ = anchor_p;
  t_anchor_s_ = best_t_s_;
  best_stat_ = std::numeric_limits<double>::infinity();
  // Saturated: a clipped rate since the anchor this stride's integration started from.
  const bool saturated = last_saturated_t_s_ && *last_saturated_t_s_ >= stride_from_s_;
  if (pending_ || !std::isfinite(stride_from_s_)) stride_from_s_ = t_anchor_s_;
  if (!pending_) return std::nullopt;
  const Pending pending = *pending_;
  pending_.reset();
  if (pending.discard || saturated) {
    ++counters_.strides_discarded;
    counters_.strides_saturated += saturated ? 1 : 0;
    return std::nullopt;
  }
  StrideEvent e;
  e.t_start_s = pending.t_start_s;
  e.t_end_s = pending.t_end_s;
  e.dz_m = d.z();
  e.length_m = std::hypot(d.x(), d.y());
  e.stance_rate_rads = least_rate_rads_;
  stance_rates_.push_back(least_rate_rads_);
  if (static_cast<int>(stance_rates_.size()) > kMountStrides) stance_rates_.pop_front();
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
  track.leg = d.leg_axis();
  track.mount = d.found_mount();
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
