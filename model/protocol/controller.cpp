// The stairs protocol controller: HR zones with hysteresis and debounce -> cues, the
// follow-up of each cue, HR loss, periods and the session timer (METHOD.md section 4;
// HRmax by seed eq. 5.1). See controller.h for the states and rules.
#include "model/protocol/controller.h"
#include "model/text/number_format.h"

#include <algorithm>
#include <cmath>

namespace physiod::protocol {

std::string_view to_string(Cue c) {
  switch (c) {
    case Cue::none: return "none";
    case Cue::go_up: return "go_up";
    case Cue::go_down: return "go_down";
    case Cue::stop: return "stop";
  }
  return "?";
}

std::string_view to_string(EventKind k) {
  switch (k) {
    case EventKind::session_started: return "session_started";
    case EventKind::cue: return "cue";
    case EventKind::cue_followed: return "cue_followed";
    case EventKind::cue_not_followed: return "cue_not_followed";
    case EventKind::stop_cleared: return "stop_cleared";
    case EventKind::hr_lost: return "hr_lost";
    case EventKind::hr_recovered: return "hr_recovered";
    case EventKind::period_completed: return "period_completed";
    case EventKind::session_ended: return "session_ended";
  }
  return "?";
}

std::string_view to_string(ProtocolState s) {
  switch (s) {
    case ProtocolState::waiting_start: return "waiting_start";
    case ProtocolState::running: return "running";
    case ProtocolState::ended: return "ended";
  }
  return "?";
}

std::string_view to_string(HrStatus s) {
  switch (s) {
    case HrStatus::no_sample_yet: return "no_sample_yet";
    case HrStatus::ok: return "ok";
    case HrStatus::lost: return "lost";
  }
  return "?";
}

std::string_view to_string(PeriodState s) {
  switch (s) {
    case PeriodState::no_ascent: return "no_ascent";
    case PeriodState::ascent: return "ascent";
    case PeriodState::descent: return "descent";
  }
  return "?";
}

std::string_view to_string(InputStatus s) {
  switch (s) {
    case InputStatus::used: return "used";
    case InputStatus::hr_missing: return "hr_missing";
    case InputStatus::phase_repeated: return "phase_repeated";
    case InputStatus::refused: return "refused";
    case InputStatus::after_end: return "after_end";
    case InputStatus::already_started: return "already_started";
  }
  return "?";
}

double hr_max_bpm_for_age(double age_years) { return 205.8 - 0.685 * age_years; }

namespace {

std::string percent(double fraction) { return text::fixed(100.0 * fraction, 0) + " %"; }

bool finite_in(double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; }

// The phase that follows each cue.
ExercisePhase cued_phase(Cue c) {
  switch (c) {
    case Cue::go_up: return ExercisePhase::ascending;
    case Cue::go_down: return ExercisePhase::descending;
    case Cue::stop:
    case Cue::none: break;
  }
  return ExercisePhase::rest;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size(), m = n / 2;
  return n % 2 == 1 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

}  // namespace

std::string validate(const ProtocolOptions& o) {
  if (!o.age_years && !o.hr_max_bpm)
    return "age_years or a measured hr_max_bpm is required: the HR thresholds are fractions of HRmax";
  if (o.age_years && !finite_in(*o.age_years, kMinAgeYears, kMaxAgeYears))
    return "age_years must lie in [10, 100] (got " + text::fixed(*o.age_years, 1) + ")";
  if (o.hr_max_bpm && !finite_in(*o.hr_max_bpm, 100.0, 240.0))
    return "hr_max_bpm must lie in [100, 240] bpm (got " + text::fixed(*o.hr_max_bpm, 1) + ")";
  if (!finite_in(o.lower_fraction, 0.0, 1.0) || !finite_in(o.upper_fraction, 0.0, 1.0) ||
      !finite_in(o.stop_fraction, 0.0, 1.0) || !(o.lower_fraction > 0.0))
    return "lower_fraction, upper_fraction and stop_fraction must lie in (0, 1]";
  if (!(o.lower_fraction < o.upper_fraction && o.upper_fraction < o.stop_fraction))
    return "the fractions must satisfy lower < upper < stop (got " + text::fixed(o.lower_fraction, 3) + ", " +
           text::fixed(o.upper_fraction, 3) + ", " + text::fixed(o.stop_fraction, 3) + ")";
  if (!std::isfinite(o.hysteresis_fraction) || o.hysteresis_fraction < 0.0 ||
      2.0 * o.hysteresis_fraction >= o.upper_fraction - o.lower_fraction)
    return "hysteresis_fraction must be >= 0 and below half of upper - lower (got " +
           text::fixed(o.hysteresis_fraction, 3) + "): the high and low zones must not overlap";
  if (o.median_breaths < 1 || o.median_breaths > 9 || o.median_breaths % 2 == 0)
    return "median_breaths must be odd, 1..9 (got " + std::to_string(o.median_breaths) + ")";
  if (!std::isfinite(o.debounce_s) || o.debounce_s < 0.0) return "debounce_s must be finite and >= 0";
  if (!std::isfinite(o.hr_lost_s) || !(o.hr_lost_s > 0.0)) return "hr_lost_s must be positive and finite";
  if (!std::isfinite(o.hr_valid_min_bpm) || !std::isfinite(o.hr_valid_max_bpm) || o.hr_valid_min_bpm < 0.0 ||
      !(o.hr_valid_min_bpm < o.hr_valid_max_bpm))
    return "the plausible HR range must satisfy 0 <= hr_valid_min_bpm < hr_valid_max_bpm";
  if (!std::isfinite(o.session_s) || !(o.session_s > 0.0)) return "session_s must be positive and finite";
  if (!std::isfinite(o.follow_timeout_s) || !(o.follow_timeout_s > 0.0))
    return "follow_timeout_s must be positive and finite";
  if (!std::isfinite(o.min_bout_s) || !(o.min_bout_s > 0.0)) return "min_bout_s must be positive and finite";
  if (!std::isfinite(o.baseline_s) || o.baseline_s < 0.0 || o.baseline_s >= o.session_s)
    return "baseline_s must be finite, >= 0 and shorter than the session";
  if (!std::isfinite(o.recovery_s) || o.recovery_s < 0.0) return "recovery_s must be finite and >= 0";
  return {};
}

ProtocolControllerCreated ProtocolController::create(const ProtocolOptions& options) {
  ProtocolControllerCreated r;
  r.message = validate(options);
  if (r.message.empty()) r.controller = ProtocolController(options);
  return r;
}

ProtocolController::ProtocolController(const ProtocolOptions& o) : options_(o) {
  hr_max_bpm_ = o.hr_max_bpm ? *o.hr_max_bpm : hr_max_bpm_for_age(*o.age_years);
  upper_bpm_ = o.upper_fraction * hr_max_bpm_;
  lower_bpm_ = o.lower_fraction * hr_max_bpm_;
  stop_bpm_ = o.stop_fraction * hr_max_bpm_;
  hysteresis_bpm_ = o.hysteresis_fraction * hr_max_bpm_;
  window_.reserve(static_cast<std::size_t>(o.median_breaths));
}

void ProtocolController::Hold::set(bool condition, double t_s) {
  if (condition && !on) {
    on = true;
    since_s = t_s;
  } else if (!condition) {
    on = false;
  }
}

ProtocolEvent ProtocolController::event(EventKind kind, double t_s) const {
  ProtocolEvent e;
  e.kind = kind;
  e.t_s = t_s;
  e.phase = phase_;
  e.hr_bpm = smoothed_bpm_;
  e.periods = periods_;
  return e;
}

FeedResult ProtocolController::start(double t_s) {
  FeedResult r;
  if (state_ == ProtocolState::ended) {
    r.status = InputStatus::after_end;
    ++counters_.after_end;
    return r;
  }
  if (state_ != ProtocolState::waiting_start) {
    r.status = InputStatus::already_started;
    return r;
  }
  if (!std::isfinite(t_s) || (std::isfinite(last_input_s_) && t_s < last_input_s_)) {
    r.status = InputStatus::refused;
    ++counters_.refused;
    return r;
  }
  last_input_s_ = t_s;
  start_session(t_s, "explicit start", r);
  return r;
}

void ProtocolController::start_session(double t_s, std::string_view how, FeedResult& r) {
  state_ = ProtocolState::running;
  start_s_ = t_s;
  phase_since_s_ = t_s;
  ProtocolEvent e = event(EventKind::session_started, t_s);
  e.ref_t_s = t_s;
  e.duration_s = 0.0;
  e.reason = "session started (" + std::string(how) + "), " + text::fixed(options_.session_s, 1) + " s; HRmax " +
             text::fixed(hr_max_bpm_, 1) + " bpm" + (options_.hr_max_bpm ? " (measured)" : " (205.8 - 0.685 x age)") +
             ", zones " + text::fixed(lower_bpm_, 1) + " - " + text::fixed(upper_bpm_, 1) + " bpm, ceiling " + text::fixed(stop_bpm_, 1) + " bpm";
  r.events.push_back(std::move(e));
}

bool ProtocolController::begin(double t_s, FeedResult& r) {
  if (state_ == ProtocolState::ended) {
    r.status = InputStatus::after_end;
    ++counters_.after_end;
    return false;
  }
  if (!std::isfinite(t_s) || (std::isfinite(last_input_s_) && t_s < last_input_s_)) {
    r.status = InputStatus::refused;
    ++counters_.refused;
    return false;
  }
  last_input_s_ = t_s;
  if (state_ == ProtocolState::waiting_start) start_session(t_s, "first sample", r);
  advance(t_s, r);
  if (state_ == ProtocolState::ended) {
    r.status = InputStatus::after_end;
    ++counters_.after_end;
    return false;
  }
  return true;
}

FeedResult ProtocolController::tick(double t_s) {
  FeedResult r;
  ++counters_.ticks;
  if (state_ == ProtocolState::waiting_start) {
    // The clock alone does not start a session; it only has to keep time order.
    if (!std::isfinite(t_s) || (std::isfinite(last_input_s_) && t_s < last_input_s_)) {
      r.status = InputStatus::refused;
      ++counters_.refused;
    } else {
      last_input_s_ = t_s;
    }
    return r;
  }
  begin(t_s, r);
  return r;
}

void ProtocolController::advance(double t_s, FeedResult& r) {
  // Nothing is dated after the session end: an input past it reveals what was due before.
  const double end_s = start_s_ + options_.session_s;
  const double t = std::min(t_s, end_s);

  if (hr_status_ != HrStatus::lost) {
    const double ref_s = std::isfinite(last_hr_s_) ? last_hr_s_ : start_s_;
    if (t - ref_s > options_.hr_lost_s) {
      hr_status_ = HrStatus::lost;
      ++counters_.hr_lost;
      window_.clear();
      smoothed_bpm_ = kNoValue;
      high_ = low_ = ceiling_ = false;
      go_down_hold_.on = go_up_hold_.on = stop_hold_.on = clear_hold_.on = false;
      ProtocolEvent e = event(EventKind::hr_lost, t);
      e.ref_t_s = ref_s;
      e.duration_s = t - ref_s;
      e.reason = "no valid heart rate for " + text::fixed(t - ref_s, 1) + " s (more than " + text::fixed(options_.hr_lost_s, 1) +
                 " s): no HR cue until it returns";
      r.events.push_back(std::move(e));
    }
  }

  if (outstanding_ != Cue::none && !not_followed_flagged_ && t - cue_t_s_ >= options_.follow_timeout_s) {
    not_followed_flagged_ = true;
    ++counters_.cues_not_followed;
    ProtocolEvent e = event(EventKind::cue_not_followed, t);
    e.cue = outstanding_;
    e.ref_t_s = cue_t_s_;
    e.duration_s = t - cue_t_s_;
    e.reason = "phase still " + std::string(to_string(phase_)) + " " + text::fixed(t - cue_t_s_, 1) + " s after the " +
               std::string(to_string(outstanding_)) + " cue (expected " +
               std::string(to_string(cued_phase(outstanding_))) + ")";
    r.events.push_back(std::move(e));
  }

  if (!baseline_done_ && t >= start_s_ + options_.baseline_s) {
    baseline_done_ = true;
    if (last_cue_ == Cue::none && !stop_standing_ && phase_ != ExercisePhase::ascending) {
      ProtocolEvent e = event(EventKind::cue, start_s_ + options_.baseline_s);
      e.cue = Cue::go_up;
      e.ref_t_s = start_s_;
      e.duration_s = options_.baseline_s;
      e.reason = "rest baseline of " + text::fixed(options_.baseline_s, 1) + " s done: go_up";
      issue_event(std::move(e), r);
    }
  }

  update_periods(t, r);

  if (t_s >= end_s) {
    if (period_state_ == PeriodState::descent)
      complete_period(end_s, phase_ == ExercisePhase::descending ? end_s : last_down_end_s_, r);
    state_ = ProtocolState::ended;
    ProtocolEvent e = event(EventKind::session_ended, end_s);
    e.ref_t_s = start_s_;
    e.duration_s = options_.session_s;
    e.reason = "session time " + text::fixed(options_.session_s, 1) + " s reached; " + std::to_string(periods_) +
               (periods_ == 1 ? " period" : " periods");
    r.events.push_back(std::move(e));
  }
}

void ProtocolController::update_periods(double t_s, FeedResult& r) {
  const double open_s = t_s - phase_since_s_;
  const double up_s = up_s_ + (phase_ == ExercisePhase::ascending ? open_s : 0.0);
  const double down_s = down_s_ + (phase_ == ExercisePhase::descending ? open_s : 0.0);
  switch (period_state_) {
    case PeriodState::no_ascent:
      if (up_s >= options_.min_bout_s) {
        period_state_ = PeriodState::ascent;
        period_start_s_ = up_onset_s_;
        down_s_ = 0.0;
      }
      break;
    case PeriodState::ascent:
      if (down_s >= options_.min_bout_s) {
        period_state_ = PeriodState::descent;
        up_s_ = 0.0;
      }
      break;
    case PeriodState::descent:
      if (up_s >= options_.min_bout_s) {
        complete_period(t_s, last_down_end_s_, r);
        period_state_ = PeriodState::ascent;
        period_start_s_ = up_onset_s_;
        down_s_ = 0.0;
      }
      break;
  }
}

void ProtocolController::complete_period(double t_s, double end_s, FeedResult& r) {
  ++periods_;
  ProtocolEvent e = event(EventKind::period_completed, t_s);
  e.ref_t_s = period_start_s_;
  e.duration_s = end_s - period_start_s_;
  e.reason = "period " + std::to_string(periods_) + ": ascent from " + text::fixed(period_start_s_, 1) +
             " s, descent ending at " + text::fixed(end_s, 1) + " s";
  r.events.push_back(std::move(e));
}

void ProtocolController::close_segment(double t_s) {
  const double d = t_s - phase_since_s_;
  if (phase_ == ExercisePhase::ascending) up_s_ += d;
  if (phase_ == ExercisePhase::descending) {
    down_s_ += d;
    last_down_end_s_ = t_s;
  }
}

void ProtocolController::open_segment(ExercisePhase p, double t_s) {
  phase_ = p;
  phase_since_s_ = t_s;
  if (p == ExercisePhase::ascending) {
    // Waiting for a descent: a descending run that ended before min_bout_s was a flicker.
    if (period_state_ == PeriodState::ascent) down_s_ = 0.0;
    if (up_s_ == 0.0) up_onset_s_ = t_s;
  } else if (p == ExercisePhase::descending) {
    // Waiting for an ascent: likewise an ascending run shorter than min_bout_s.
    if (period_state_ != PeriodState::ascent) up_s_ = 0.0;
  }
}

void ProtocolController::update_go_holds(double t_s) {
  go_down_hold_.set(high_ && phase_ == ExercisePhase::ascending, t_s);
  go_up_hold_.set(low_ && phase_ == ExercisePhase::descending, t_s);
}

FeedResult ProtocolController::feed(const PhaseChange& c) {
  FeedResult r;
  ++counters_.phase_changes;
  const std::optional<ExercisePhase> p = exercise_phase_from_code(static_cast<int>(c.phase));
  if (!p) {
    r.status = InputStatus::refused;
    ++counters_.refused;
    return r;
  }
  if (!begin(c.t_s, r)) return r;
  if (*p == phase_) {
    r.status = InputStatus::phase_repeated;
    return r;
  }
  close_segment(c.t_s);
  open_segment(*p, c.t_s);
  if (outstanding_ != Cue::none && *p == cued_phase(outstanding_)) {
    ++counters_.cues_followed;
    ProtocolEvent e = event(EventKind::cue_followed, c.t_s);
    e.cue = outstanding_;
    e.ref_t_s = cue_t_s_;
    e.duration_s = c.t_s - cue_t_s_;
    e.reason = "phase " + std::string(to_string(*p)) + " " + text::fixed(c.t_s - cue_t_s_, 1) + " s after the " +
               std::string(to_string(outstanding_)) + " cue";
    r.events.push_back(std::move(e));
    outstanding_ = Cue::none;
  }
  update_go_holds(c.t_s);
  update_periods(c.t_s, r);
  return r;
}

FeedResult ProtocolController::feed(const HrSample& s) {
  FeedResult r;
  ++counters_.hr_samples;
  if (!begin(s.t_s, r)) return r;
  if (!finite_in(s.hr_bpm, options_.hr_valid_min_bpm, options_.hr_valid_max_bpm)) {
    r.status = InputStatus::hr_missing;
    ++counters_.hr_missing;
    return r;
  }
  breath(s.t_s, s.hr_bpm, r);
  return r;
}

void ProtocolController::breath(double t_s, double hr_bpm, FeedResult& r) {
  if (hr_status_ == HrStatus::lost) {
    const double ref_s = std::isfinite(last_hr_s_) ? last_hr_s_ : start_s_;
    ProtocolEvent e = event(EventKind::hr_recovered, t_s);
    e.ref_t_s = ref_s;
    e.duration_s = t_s - ref_s;
    e.reason = "heart rate back after a " + text::fixed(t_s - ref_s, 1) + " s gap";
    r.events.push_back(std::move(e));
  }
  hr_status_ = HrStatus::ok;
  last_hr_s_ = t_s;

  if (window_.size() == static_cast<std::size_t>(options_.median_breaths)) window_.erase(window_.begin());
  window_.push_back(hr_bpm);
  smoothed_bpm_ = median(window_);
  const double h = hysteresis_bpm_, hr = smoothed_bpm_;
  if (hr > upper_bpm_) high_ = true;
  else if (hr < upper_bpm_ - h) high_ = false;
  if (hr < lower_bpm_) low_ = true;
  else if (hr > lower_bpm_ + h) low_ = false;
  if (hr > stop_bpm_) ceiling_ = true;
  else if (hr < stop_bpm_ - h) ceiling_ = false;

  const double debounce_s = options_.debounce_s;
  if (!stop_standing_) {
    stop_hold_.set(ceiling_, t_s);
    if (stop_hold_.on && stop_hold_.held_s(t_s) >= debounce_s && hr > stop_bpm_)
      issue(Cue::stop, t_s, stop_bpm_, stop_hold_,
            "above the safety ceiling " + text::fixed(stop_bpm_, 1) + " bpm (" + percent(options_.stop_fraction) +
                " of HRmax " + text::fixed(hr_max_bpm_, 1) + " bpm)",
            r);
  } else {
    clear_hold_.set(!ceiling_, t_s);
    if (clear_hold_.on && clear_hold_.held_s(t_s) >= debounce_s) {
      stop_standing_ = false;
      stop_hold_.on = false;
      ProtocolEvent e = event(EventKind::stop_cleared, t_s);
      e.cue = Cue::stop;
      e.threshold_bpm = stop_bpm_ - h;
      e.ref_t_s = stop_t_s_;
      e.duration_s = clear_hold_.held_s(t_s);
      e.reason = "smoothed HR " + text::fixed(hr, 1) + " bpm below " + text::fixed(stop_bpm_ - h, 1) +
                 " bpm (safety ceiling - hysteresis) for " + text::fixed(clear_hold_.held_s(t_s), 1) + " s";
      r.events.push_back(std::move(e));
      if (outstanding_ == Cue::stop) outstanding_ = Cue::none;
    }
  }

  update_go_holds(t_s);
  if (stop_standing_) return;
  if (go_down_hold_.on && go_down_hold_.held_s(t_s) >= debounce_s && hr > upper_bpm_ && outstanding_ != Cue::go_down)
    issue(Cue::go_down, t_s, upper_bpm_, go_down_hold_,
          "above the upper threshold " + text::fixed(upper_bpm_, 1) + " bpm (" + percent(options_.upper_fraction) +
              " of HRmax " + text::fixed(hr_max_bpm_, 1) + " bpm)",
          r);
  else if (go_up_hold_.on && go_up_hold_.held_s(t_s) >= debounce_s && hr < lower_bpm_ && outstanding_ != Cue::go_up)
    issue(Cue::go_up, t_s, lower_bpm_, go_up_hold_,
          "below the lower threshold " + text::fixed(lower_bpm_, 1) + " bpm (" + percent(options_.lower_fraction) +
              " of HRmax " + text::fixed(hr_max_bpm_, 1) + " bpm)",
          r);
}

void ProtocolController::issue(Cue cue, double t_s, double threshold_bpm, const Hold& hold, std::string reason,
                               FeedResult& r) {
  ProtocolEvent e = event(EventKind::cue, t_s);
  e.cue = cue;
  e.threshold_bpm = threshold_bpm;
  e.ref_t_s = hold.since_s;
  e.duration_s = hold.held_s(t_s);
  e.reason = "smoothed HR " + text::fixed(smoothed_bpm_, 1) + " bpm " + reason + " for " + text::fixed(hold.held_s(t_s), 1) +
             " s while " + std::string(to_string(phase_)) + ": " + std::string(to_string(cue));
  issue_event(std::move(e), r);
}

void ProtocolController::issue_event(ProtocolEvent e, FeedResult& r) {
  const Cue cue = e.cue;
  const double t_s = e.t_s;
  r.events.push_back(std::move(e));
  last_cue_ = cue;
  cue_t_s_ = t_s;
  not_followed_flagged_ = false;
  // A cue given in its own direction (a stop at rest) has nothing left to follow.
  outstanding_ = phase_ == cued_phase(cue) ? Cue::none : cue;
  switch (cue) {
    case Cue::go_down: ++counters_.cues_go_down; break;
    case Cue::go_up: ++counters_.cues_go_up; break;
    case Cue::stop:
      ++counters_.cues_stop;
      stop_standing_ = true;
      stop_t_s_ = t_s;
      clear_hold_.on = false;
      break;
    case Cue::none: break;
  }
}

}  // namespace physiod::protocol
