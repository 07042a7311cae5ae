// The stairs protocol controller: a pure streaming state machine that turns heart rate and
// the exercise phase into the coach's cues (METHOD.md section 4, "The stairs protocol";
// seed 5.2.1, 6.2.2). The athlete climbs until HR exceeds the upper threshold (80 % of
// HRmax), descends until it falls below the lower one (60 %), and so on for 12 minutes;
// a period is one ascent plus the following descent.
//
// HRmax = 205.8 - 0.685 * age (seed eq. 5.1; Inbar et al. 1994, Med Sci Sports Exerc 26:538),
// unless a measured HRmax is given.
//
// Inputs, in time order (t_s: seconds on the session clock, never decreasing):
//   feed(HrSample)     one heart rate per breath (2-4 s apart; breaths may be missing, and a
//                      value that is not finite or outside the plausible range counts as missing)
//   feed(PhaseChange)  the phase detector's output (DESIGN.md codes; level counts as neither
//                      ascending nor descending). Before the first change the phase is rest.
//   tick(t_s)          the clock alone, so that timers fire without samples (e.g. at 1 Hz:
//                      a timer event comes at the first input at or past its due time).
//   start(t_s)         an explicit session start; otherwise the first sample starts it.
// Each call returns the events it produced, in order.
//
// Smoothing: the median of the last 3 valid breaths (option). A median rejects one wild
// breath outright (a strap artefact, a missed beat halving the rate), where an
// exponential average of a few seconds only dilutes it, and it costs one breath of lag
// (~3 s) on a ramp with no tuning to the breath rate. The window is emptied when HR is lost,
// so stale breaths never mix with new ones.
//
// Cue logic (decided at breaths, since only a breath brings new HR):
//   Zones have hysteresis (Schmitt triggers on the smoothed HR, band h = 2 % HRmax):
//     high: on above upper, off below upper - h; low: on below lower, off above lower + h;
//     ceiling: on above stop, off below stop - h.
//   Debounce: a condition must hold for debounce_s (5 s, longer than the longest normal
//   breath interval, so at least two consecutive breaths agree) before it acts, and the
//   breath that acts must itself be beyond the threshold (not merely inside the band).
//     go_down  high and ascending, held debounce_s (the hold starts at the later of the
//              breath that turned high on and the change to ascending; level or any other
//              phase resets it), and go_down is not already the outstanding cue.
//     go_up    low and descending, likewise.
//     stop     ceiling, in any phase, held debounce_s. Priority: it supersedes an outstanding
//              go cue, and no go cue is issued while the stop stands. The stop stands until
//              the ceiling has been off for debounce_s ("stop_cleared").
//   Rest baseline: the session opens with baseline_s (150 s) of rest, the pre-exercise
//   baseline the identification subtracts (METHOD.md, offsets: the seed's first 150
//   samples); when it has passed, the first go_up is given ("rest baseline of 150 s
//   done"), unless a cue was given meanwhile, a stop stands or the athlete already climbs.
//   A cue is outstanding until the phase changes to its direction (go_down: descending,
//   go_up: ascending, stop: rest; a stop given at rest has nothing to follow) ->
//   "cue_followed", or another cue supersedes it. If the phase has not changed to the cued
//   direction follow_timeout_s (20 s) after the cue -> "cue_not_followed" (once per cue; it
//   stays outstanding, so it is not repeated meanwhile: that, with the hysteresis and the
//   debounce, is what keeps cues from flapping).
//
// Periods: an ascent bout then a descent bout, each of at least min_bout_s of ascending
// (descending) time, level time within a bout ignored. A shorter run of the opposite
// direction inside a bout is a detector flicker and is dropped. A period is complete, and
// counted, when the next ascent bout is established or the session ends after its descent.
//
// States:
//   ProtocolState  waiting_start -> running -> ended (session_s after the start; terminal:
//                  later inputs are ignored, the safety stop included).
//   HrStatus       no_sample_yet / ok / lost (no valid HR for more than hr_lost_s, counted
//                  from the last valid breath or the session start; "hr_lost", then
//                  "hr_recovered" at the next valid breath). While lost no HR cue is decided
//                  and the debounce holds restart.
//   Cue            the outstanding cue (none, go_up, go_down, stop) and whether a stop stands.
//   PeriodState    no_ascent / ascent (waiting for its descent) / descent (waiting for the
//                  next ascent or the end).
//
// Units: times in s, heart rates in bpm, fractions of HRmax as ratios (0.8 = 80 %).
//
// Pure: the standard library only; no I/O, no clock, no threads.
#pragma once

#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "model/common/exercise_phase.h"

namespace physiod::protocol {

// "No value" in event fields and accessors.
inline constexpr double kNoValue = std::numeric_limits<double>::quiet_NaN();

// HRmax from age (seed eq. 5.1): 205.8 - 0.685 * age_years, bpm, for ages in
// [kMinAgeYears, kMaxAgeYears] (the range the options accept).
double hr_max_bpm_for_age(double age_years);
inline constexpr double kMinAgeYears = 10.0;
inline constexpr double kMaxAgeYears = 100.0;

struct ProtocolOptions {
  std::optional<double> age_years;       // years, 10..100; for HRmax by seed eq. 5.1
  std::optional<double> hr_max_bpm;      // measured HRmax (100..240 bpm); overrides the formula
  // One of the two is required: the thresholds have no safe default.
  double upper_fraction = 0.80;          // go_down above this fraction of HRmax (METHOD.md 4)
  double lower_fraction = 0.60;          // go_up below this fraction of HRmax (METHOD.md 4)
  double stop_fraction = 0.90;           // safety ceiling: stop above it, in any phase
  double hysteresis_fraction = 0.02;     // zone band h, fraction of HRmax (~3.7 bpm at 185):
                                         // about 4 SD of median-of-3 HR noise (1.5 bpm per breath)
  int median_breaths = 3;                // smoothing window, breaths (odd, 1..9; 1: no smoothing)
  double debounce_s = 5.0;               // hold time before a zone condition acts (>= 0)
  double hr_lost_s = 10.0;               // warn when no valid HR for more than this
  double hr_valid_min_bpm = 30.0;        // breaths outside [min, max] count as missing
  double hr_valid_max_bpm = 240.0;
  double session_s = 720.0;              // session length: 12 min (METHOD.md 4)
  double follow_timeout_s = 20.0;        // cue_not_followed when the phase has not turned by then
  double min_bout_s = 5.0;               // shortest ascent / descent counted for periods (> 0)
  double baseline_s = 150.0;             // rest before the first go_up (>= 0; 0: go_up at the start)
  // The recovery recorded after session_ended, after which the session stops by itself
  // (issue 14: 2 min, the heart rate's fast recovery phase). The controller is silent
  // then (ended); the session's stages time it.
  double recovery_s = 120.0;
};

// Empty when the options are usable, else why not (the first problem found).
std::string validate(const ProtocolOptions& o);

struct HrSample {
  double t_s = 0.0;
  double hr_bpm = 0.0;
};

struct PhaseChange {
  double t_s = 0.0;
  ExercisePhase phase = ExercisePhase::rest;
};

enum class Cue { none, go_up, go_down, stop };
std::string_view to_string(Cue c);

enum class EventKind {
  session_started,
  cue,               // a cue (go_up, go_down, stop) was issued
  cue_followed,      // the phase changed to the cued direction
  cue_not_followed,  // follow_timeout_s after the cue, the phase had not
  stop_cleared,      // the ceiling has been off for debounce_s: the stop no longer stands
  hr_lost,
  hr_recovered,
  period_completed,
  session_ended,
};
std::string_view to_string(EventKind k);

// One event. t_s is when the controller decided: the time of the input that revealed it
// (for timers, the first input at or past the due time), except that nothing is dated after
// the session end: an input past the end dates what it reveals at the end. Fields not listed
// for a kind are NaN.
struct ProtocolEvent {
  EventKind kind = EventKind::cue;
  Cue cue = Cue::none;       // cue: the cue; cue_followed / cue_not_followed / stop_cleared: the cue concerned
  double t_s = 0.0;
  std::string reason;
  ExercisePhase phase = ExercisePhase::rest; // the phase at t_s
  double hr_bpm = kNoValue;             // the smoothed HR at t_s (cue, stop_cleared: the triggering value)
  double threshold_bpm = kNoValue;      // cue: the threshold crossed; stop_cleared: the clearing level (stop - h)
  // ref_t_s and duration_s, by kind:
  //   cue                  when the debounced condition began; how long it held
  //   cue_followed         the cue's time; the latency to the phase change
  //   cue_not_followed     the cue's time; t_s - the cue's time
  //   stop_cleared         the stop cue's time; how long the ceiling had been off
  //   hr_lost              the last valid breath (or the session start); the gap so far
  //   hr_recovered         the last valid breath before the gap; the gap
  //   period_completed     the start of the period's ascent; the period's length (to the end of its descent)
  //   session_started      t_s; 0
  //   session_ended        the session start; the session length
  double ref_t_s = kNoValue;
  double duration_s = kNoValue;
  int periods = 0;           // periods completed so far (after this event)
};

enum class ProtocolState { waiting_start, running, ended };
std::string_view to_string(ProtocolState s);
enum class HrStatus { no_sample_yet, ok, lost };
std::string_view to_string(HrStatus s);
enum class PeriodState { no_ascent, ascent, descent };
std::string_view to_string(PeriodState s);

// What the controller did with an input.
enum class InputStatus {
  used,
  hr_missing,       // HR not finite or outside the plausible range: treated as a missing breath
  phase_repeated,   // the phase was already that one
  refused,          // t_s earlier than the previous input, not finite, or an unknown phase code
  after_end,        // the session had ended (the input that ends it included)
  already_started,  // start() after the session had started
};
std::string_view to_string(InputStatus s);

struct FeedResult {
  InputStatus status = InputStatus::used;
  std::vector<ProtocolEvent> events;
};

struct ProtocolCounters {
  long hr_samples = 0;        // feed(HrSample) calls
  long hr_missing = 0;
  long phase_changes = 0;     // feed(PhaseChange) calls
  long ticks = 0;
  long refused = 0;
  long after_end = 0;
  long cues_go_down = 0;
  long cues_go_up = 0;
  long cues_stop = 0;
  long cues_followed = 0;
  long cues_not_followed = 0;
  long hr_lost = 0;
};

struct ProtocolControllerCreated;

class ProtocolController {
 public:
  // The only way to build one: refused options give no object (see validate()).
  static ProtocolControllerCreated create(const ProtocolOptions& options);

  FeedResult feed(const HrSample& s);
  FeedResult feed(const PhaseChange& c);
  FeedResult tick(double t_s);
  FeedResult start(double t_s);

  ProtocolState state() const { return state_; }
  HrStatus hr_status() const { return hr_status_; }
  PeriodState period_state() const { return period_state_; }
  ExercisePhase phase() const { return phase_; }
  Cue outstanding_cue() const { return outstanding_; }
  Cue last_cue() const { return last_cue_; }
  bool stop_standing() const { return stop_standing_; }
  int periods() const { return periods_; }
  const ProtocolCounters& counters() const { return counters_; }
  const ProtocolOptions& options() const { return options_; }

  double hr_max_bpm() const { return hr_max_bpm_; }
  double upper_bpm() const { return upper_bpm_; }
  double lower_bpm() const { return lower_bpm_; }
  double stop_bpm() const { return stop_bpm_; }
  double hysteresis_bpm() const { return hysteresis_bpm_; }
  double smoothed_hr_bpm() const { return smoothed_bpm_; }  // NaN when none
  double session_start_s() const { return start_s_; }       // NaN before the start

 private:
  // A debounced condition: since when it has held (at breaths and phase changes).
  struct Hold {
    bool on = false;
    double since_s = 0.0;
    void set(bool condition, double t_s);
    double held_s(double t_s) const { return t_s - since_s; }
  };

  explicit ProtocolController(const ProtocolOptions& options);
  // Common front of every input: order check, session start, timers up to t_s.
  // False when the input must not be processed further (status set in r).
  bool begin(double t_s, FeedResult& r);
  void start_session(double t_s, std::string_view how, FeedResult& r);
  void advance(double t_s, FeedResult& r);
  void update_periods(double t_s, FeedResult& r);
  void complete_period(double t_s, double end_s, FeedResult& r);
  void close_segment(double t_s);
  void open_segment(ExercisePhase p, double t_s);
  void update_go_holds(double t_s);
  void breath(double t_s, double hr_bpm, FeedResult& r);
  void issue(Cue cue, double t_s, double threshold_bpm, const Hold& hold, std::string reason, FeedResult& r);
  void issue_event(ProtocolEvent e, FeedResult& r);
  ProtocolEvent event(EventKind kind, double t_s) const;

  ProtocolOptions options_;
  double hr_max_bpm_ = 0.0, upper_bpm_ = 0.0, lower_bpm_ = 0.0, stop_bpm_ = 0.0, hysteresis_bpm_ = 0.0;

  ProtocolState state_ = ProtocolState::waiting_start;
  ProtocolCounters counters_;
  double last_input_s_ = kNoValue;
  double start_s_ = kNoValue;

  // Heart rate.
  HrStatus hr_status_ = HrStatus::no_sample_yet;
  double last_hr_s_ = kNoValue;                // last valid breath
  std::vector<double> window_;       // the last median_breaths valid HRs, oldest first
  double smoothed_bpm_ = kNoValue;
  bool high_ = false, low_ = false, ceiling_ = false;  // zone Schmitt triggers

  // Cues.
  Hold go_down_hold_, go_up_hold_, stop_hold_, clear_hold_;
  Cue outstanding_ = Cue::none, last_cue_ = Cue::none;
  double cue_t_s_ = 0.0;             // the last cue's time (the outstanding one's, if any)
  double stop_t_s_ = 0.0;
  bool not_followed_flagged_ = false;
  bool stop_standing_ = false;
  bool baseline_done_ = false;       // the baseline's end has been handled

  // ExercisePhase and periods.
  ExercisePhase phase_ = ExercisePhase::rest;
  double phase_since_s_ = 0.0;
  PeriodState period_state_ = PeriodState::no_ascent;
  double up_s_ = 0.0, down_s_ = 0.0;  // ascending / descending time of the bout being established
  double up_onset_s_ = 0.0;           // first ascending segment of the ascent candidate
  double period_start_s_ = 0.0;
  double last_down_end_s_ = 0.0;
  int periods_ = 0;
};

struct ProtocolControllerCreated {
  std::optional<ProtocolController> controller;  // empty when the options are refused
  std::string message;                           // why refused
};

}  // namespace physiod::protocol
