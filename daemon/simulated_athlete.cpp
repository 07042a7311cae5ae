// The closed-loop simulated athlete (see simulated_athlete.h).
#include "daemon/simulated_athlete.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace physiod::daemon {

namespace {

constexpr double kSkinTempC = 31.0;  // a sensor strapped to skin, a little under it

}  // namespace

ExercisePhase phase_of(Activity a) {
  switch (a) {
    case Activity::rest: return ExercisePhase::rest;
    case Activity::ascending: return ExercisePhase::ascending;
    case Activity::descending: return ExercisePhase::descending;
  }
  return ExercisePhase::rest;
}

std::string validate(const SimulatedAthleteOptions& o) {
  if (std::string e = phase::validate(o.ankle); !e.empty()) return "ankle: " + e;
  const AthleteScript& s = o.script;
  if (!(s.rest_s >= 0 && s.ascend_s >= 0 && s.descend_s >= 0 && s.period_s > 0 &&
        s.rest_s + s.ascend_s + s.descend_s <= s.period_s))
    return "the script's durations must be >= 0 and fit in its period";
  if (!(o.reaction_min_s >= 0 && o.reaction_max_s >= o.reaction_min_s && std::isfinite(o.reaction_max_s)))
    return "reaction delays must satisfy 0 <= min <= max";
  if (!(o.cue_timeout_s > 0)) return "cue_timeout_s must be positive";
  if (o.strides_per_flight < 1 || o.landing_strides < 1) return "flights and landings need at least one stride";
  if (!(o.stand_chunk_s > 0 && std::isfinite(o.stand_chunk_s))) return "stand_chunk_s must be positive";
  if (!(o.history_s > 0 && std::isfinite(o.history_s))) return "history_s must be positive";
  return {};
}

SimulatedAthlete::SimulatedAthlete(const SimulatedAthleteOptions& options)
    : options_(options), ankle_((validate(options).empty() ? options : SimulatedAthleteOptions{}).ankle),
      rng_(options.seed) {
  if (std::string e = validate(options); !e.empty()) throw std::invalid_argument("simulated athlete: " + e);
}

double SimulatedAthlete::now_s() const {
  return static_cast<double>(options_.clock.now_ns() - start_ns_) * 1e-9;
}

void SimulatedAthlete::cue(protocol::Cue c) { cue_at(c, now_s()); }

void SimulatedAthlete::cue_at(protocol::Cue c, double t_s) {
  Activity a = Activity::rest;
  switch (c) {
    case protocol::Cue::none: return;
    case protocol::Cue::go_up: a = Activity::ascending; break;
    case protocol::Cue::go_down: a = Activity::descending; break;
    case protocol::Cue::stop: a = Activity::rest; break;
  }
  std::lock_guard lock(mutex_);
  double effective_s = t_s + rng_.uniform(options_.reaction_min_s, options_.reaction_max_s);
  // Cues are obeyed in the order given, whatever the delays drawn.
  if (!pending_.empty()) effective_s = std::max(effective_s, pending_.back().effective_s);
  pending_.push_back({effective_s, a});
}

Activity SimulatedAthlete::wanted_at(double t_s) {
  while (!pending_.empty() && pending_.front().effective_s <= t_s) {
    following_ = true;
    cued_ = pending_.front().activity;
    last_cue_effective_s_ = pending_.front().effective_s;
    pending_.pop_front();
  }
  if (following_ && t_s - last_cue_effective_s_ > options_.cue_timeout_s) {
    following_ = false;
    script_origin_s_ = t_s;
  }
  if (following_) return cued_;
  const AthleteScript& s = options_.script;
  const double u = std::fmod(t_s - script_origin_s_, s.period_s);
  if (u < s.rest_s) return Activity::rest;
  if (u < s.rest_s + s.ascend_s) return Activity::ascending;
  if (u < s.rest_s + s.ascend_s + s.descend_s) return Activity::descending;
  return Activity::rest;
}

void SimulatedAthlete::append(const phase::SessionSegment& s, double t_start_s, Activity activity,
                              ExercisePhase phase) {
  ankle_.append(s);  // validated options and segments: always taken
  segments_.push_back({t_start_s, ankle_.planned_until_s(), activity, phase, following_});
  if (options_.on_plan) {
    const auto ns = [this](double t_s) { return start_ns_ + std::llround(t_s * 1e9); };
    options_.on_plan(ns(t_start_s), ns(segments_.back().t_end_s), phase);
  }
  while (segments_.size() > 1 && segments_[1].t_end_s < t_start_s - options_.history_s) segments_.pop_front();
}

void SimulatedAthlete::plan_next() {
  const double t = ankle_.planned_until_s();
  const Activity wanted = wanted_at(t);
  if (wanted == Activity::rest) {
    append({phase::SegmentKind::stand, options_.stand_chunk_s, 0}, t, Activity::rest, ExercisePhase::rest);
    return;
  }
  const Facing want = wanted == Activity::ascending ? Facing::up : Facing::down;
  const phase::SessionSegment turn{phase::SegmentKind::turn, 0.0, options_.landing_strides};
  if (facing_ != want) {
    const bool at_landing = facing_ == Facing::none || strides_into_flight_ == 0;
    facing_ = want;
    if (!at_landing) {  // turn round on the tread, then walk back what was done of the flight
      strides_into_flight_ = options_.strides_per_flight - strides_into_flight_;
      append(turn, t, wanted, ExercisePhase::level);
      return;
    }
  }
  if (strides_into_flight_ >= options_.strides_per_flight) {  // the landing's turn
    strides_into_flight_ = 0;
    append(turn, t, wanted, ExercisePhase::level);
    return;
  }
  ++strides_into_flight_;
  if (want == Facing::up) {
    append({phase::SegmentKind::ascend, 0.0, 1}, t, wanted, ExercisePhase::ascending);
  } else {
    append({phase::SegmentKind::descend, 0.0, 1}, t, wanted, ExercisePhase::descending);
  }
}

void SimulatedAthlete::advance_plan_to(double t_s) {
  while (ankle_.planned_until_s() <= t_s) plan_next();
  // Nobody asks for motion older than that (the IMU may not be running at all).
  const double oldest_s = t_s - options_.history_s;
  if (oldest_s > 0.0 && oldest_s * options_.ankle.rate_hz > static_cast<double>(first_sample_k_ + samples_.size())) {
    ankle_.skip_to(oldest_s);
    samples_.clear();
    first_sample_k_ = static_cast<long>(std::ceil(oldest_s * options_.ankle.rate_hz));
  }
}

const SimulatedAthlete::Segment& SimulatedAthlete::segment_at(double t_s) {
  advance_plan_to(t_s);
  if (segments_.empty()) plan_next();
  const auto it = std::upper_bound(segments_.begin(), segments_.end(), t_s,
                                   [](double t, const Segment& s) { return t < s.t_end_s; });
  return it == segments_.end() ? segments_.back() : *it;
}

Activity SimulatedAthlete::activity_at(double t_s) {
  std::lock_guard lock(mutex_);
  return segment_at(t_s).activity;
}

ExercisePhase SimulatedAthlete::phase_at(double t_s) {
  std::lock_guard lock(mutex_);
  return segment_at(t_s).phase;
}

bool SimulatedAthlete::following_cues_at(double t_s) {
  std::lock_guard lock(mutex_);
  return segment_at(t_s).following_cues;
}

drivers::imu::MotionState SimulatedAthlete::motion_at(double t_s) {
  std::lock_guard lock(mutex_);
  const double rate_hz = options_.ankle.rate_hz;
  const long k = std::max(0L, static_cast<long>(std::floor(t_s * rate_hz)));
  phase::ImuSample s;
  while (first_sample_k_ + static_cast<long>(samples_.size()) <= k) {
    while (!ankle_.next(s)) plan_next();
    drivers::imu::MotionState m;
    m.specific_force_mps2 = s.accel_mps2;
    m.angular_rate_rps = s.gyro_rads;
    m.field_uT = s.field_uT;
    m.temp_c = kSkinTempC;
    samples_.push_back(m);
  }
  const auto kept = static_cast<long>(std::ceil(options_.history_s * rate_hz));
  while (static_cast<long>(samples_.size()) > 1 && first_sample_k_ < k - kept) {
    samples_.pop_front();
    ++first_sample_k_;
  }
  return samples_[static_cast<std::size_t>(std::max(0L, k - first_sample_k_))];
}

}  // namespace physiod::daemon
