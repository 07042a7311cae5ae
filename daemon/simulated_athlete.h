// The athlete of physiod --simulate, closed-loop: one object that both simulated devices
// follow (the IMU wears its ankle, simulated_ankle.h; the gas analyser breathes its effort,
// simulated_analyser.h) and that obeys the coach's cues (CueListener).
//
// What it does. It starts standing, and without cues it plays the old open-loop script
// (AthleteScript: rest 2 min, up 3 min, down 2 min, rest 1 min, repeating every 8 min), so
// that physiod gives a plausible session when the protocol is not running. The first cue
// puts it under the coach: go_up -> climb, go_down -> descend, stop -> stand, each a
// reaction delay after the cue (uniform in [reaction_min_s, reaction_max_s], drawn with
// physiod::Rng from `seed`). When no cue has come for cue_timeout_s (the protocol's
// session ended, or it never cues a resting athlete) it goes back to the script, from the
// script's start (rest first).
//
// How it moves. A switchback stairwell: flights of strides_per_flight strides, a landing
// turn of landing_strides level strides (180 degrees) between flights. The motion is made
// online, one stride (or one stand of stand_chunk_s) at a time, by phase::AnkleStream, so
// that every decision lands on a stride boundary and the gait goes on without a pause. A
// change of direction: at a landing (after its turn) the flights up and down both start
// where the athlete stands, so it simply walks the other way; mid-flight it turns round on
// the tread (landing_strides turning strides) and walks back the part of the flight it
// did. A stop: it stands where it is (on the stairs or a landing).
//
// Times: seconds on the athlete's clock (now_s(): options.clock since construction). The
// query functions take a time, advance the athlete to it (deciding the strides on the way)
// and answer; a time earlier than history_s before the latest query
// gets the oldest answer kept. Thread-safe: one mutex around the state.
#pragma once

#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>

#include "daemon/cue_listener.h"
#include "drivers/imu/motion.h"
#include "drivers/monotonic_clock.h"
#include "model/common/exercise_phase.h"
#include "model/common/rng.h"
#include "model/phase/ankle_simulator.h"

namespace physiod::daemon {

// What the athlete is doing: the bout. A landing or a turn inside a climb is part of the
// climb (the heart does not notice 2.5 s of level walking); standing is rest.
enum class Activity { rest, ascending, descending };

ExercisePhase phase_of(Activity a);

// The open-loop session the athlete plays without cues (the script physiod --simulate
// played before the athlete obeyed), s from the script's start.
struct AthleteScript {
  double rest_s = 120.0;     // the resting baseline before the climb
  double ascend_s = 180.0;   // then climbing for this long
  double descend_s = 120.0;  // then descending for this long
  double period_s = 480.0;   // then standing until the period ends; then again
};

struct SimulatedAthleteOptions {
  AthleteScript script;
  double reaction_min_s = 2.0;   // delay from a cue to the decision to obey it
  double reaction_max_s = 4.0;
  double cue_timeout_s = 180.0;  // no cue for this long: back to the script (longer than any
                                 // bout the protocol asks for, ~1 min)
  int strides_per_flight = 8;    // 16 risers, two per stride: a storey of a public building
  int landing_strides = 2;       // a 180-degree landing turn in two strides
  double stand_chunk_s = 1.0;    // standing is decided this often
  double history_s = 30.0;       // how far behind the latest query answers are kept
  drivers::MonotonicClock clock;  // now_s()'s (accelerated for physiod --simulate --speed)
  std::uint32_t seed = 5;        // the reaction delays (the ankle's seed is ankle.seed)
  phase::AnkleSimulatorOptions ankle;  // rate_hz is the motion's sample rate
  // Set: told every segment of the plan as it is made, in time order, on the clock's ns
  // (the truth a simulated session is checked against). Called under the athlete's lock:
  // it must return at once and not call back.
  std::function<void(std::int64_t start_ns, std::int64_t end_ns, ExercisePhase phase)> on_plan;
};

// Empty when usable, else the first problem found.
std::string validate(const SimulatedAthleteOptions& o);

class SimulatedAthlete final : public CueListener {
 public:
  // The options must pass validate() (std::invalid_argument otherwise).
  explicit SimulatedAthlete(const SimulatedAthleteOptions& options = {});

  // A cue now (now_s()). Cue::none is ignored.
  void cue(protocol::Cue c) override;
  // A cue at t_s on the athlete's clock (for tests and replays).
  void cue_at(protocol::Cue c, double t_s);

  double now_s() const;

  // The athlete at t_s (advanced to it): the bout, what the ankle does (rest, ascending,
  // descending, or level on a landing or a turn), and the ankle sensor's motion (the
  // sample at or before t_s of the rate_hz stream, held until the next).
  Activity activity_at(double t_s);
  ExercisePhase phase_at(double t_s);
  drivers::imu::MotionState motion_at(double t_s);
  // Whether the athlete was following cues (not the script) at t_s.
  bool following_cues_at(double t_s);

 private:
  enum class Facing { none, up, down };
  struct Segment {
    double t_start_s, t_end_s;
    Activity activity;
    ExercisePhase phase;
    bool following_cues;
  };
  struct PendingCue {
    double effective_s;
    Activity activity;
  };

  void advance_plan_to(double t_s);
  void plan_next();
  Activity wanted_at(double t_s);
  void append(const phase::SessionSegment& s, double t_start_s, Activity activity, ExercisePhase phase);
  const Segment& segment_at(double t_s);

  const SimulatedAthleteOptions options_;
  const std::int64_t start_ns_ = options_.clock.now_ns();  // now_s() = 0
  std::mutex mutex_;  // guards what follows
  phase::AnkleStream ankle_;
  Rng rng_;
  std::deque<Segment> segments_;              // the last history_s of the plan, in order
  std::deque<drivers::imu::MotionState> samples_;  // the last history_s of the motion
  long first_sample_k_ = 0;                   // the index (t = k / rate_hz) of samples_.front()
  std::deque<PendingCue> pending_;            // cues heard, not yet acted on, in order
  bool following_ = false;
  Activity cued_ = Activity::rest;
  double last_cue_effective_s_ = 0.0;
  double script_origin_s_ = 0.0;
  Facing facing_ = Facing::none;
  int strides_into_flight_ = 0;               // of the flight being walked, 0: at a landing
};

}  // namespace physiod::daemon
