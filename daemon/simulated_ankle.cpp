// The simulated stair-session ankle of physiod --simulate (see simulated_ankle.h).
#include "daemon/simulated_ankle.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>


namespace physiod::daemon {

namespace {

constexpr double kRateHz = 200.0;
constexpr int kStridesPerFlight = 8;  // 16 risers: a storey of a public building
constexpr int kLandingStrides = 2;    // a switchback landing: 180 degrees in two strides

// Flights of kStridesPerFlight strides, with a landing turn between them, filling about
// `duration_s` at `cycle_s` per stride.
void add_flights(std::vector<phase::SessionSegment>& script, phase::SegmentKind kind, double duration_s,
                 double cycle_s, double turn_cycle_s) {
  const double flight_s = kStridesPerFlight * cycle_s + kLandingStrides * turn_cycle_s;
  const int flights = std::max(1, static_cast<int>(std::floor(duration_s / flight_s)));
  for (int f = 0; f < flights; ++f) {
    script.push_back({kind, 0.0, kStridesPerFlight});
    script.push_back({phase::SegmentKind::turn, 0.0, kLandingStrides});
  }
}

}  // namespace

SimulatedAnkleMotion simulated_ankle_motion(const SimulatedAnkleCycle& cycle) {
  phase::AnkleSimulatorOptions options;
  options.rate_hz = kRateHz;
  std::vector<phase::SessionSegment> script;
  script.push_back({phase::SegmentKind::stand, cycle.stand_s, 0});
  add_flights(script, phase::SegmentKind::ascend, cycle.ascend_s, options.ascent_cycle_s, options.turn_cycle_s);
  add_flights(script, phase::SegmentKind::descend, cycle.descend_s, options.descent_cycle_s, options.turn_cycle_s);
  script.push_back({phase::SegmentKind::stand, cycle.period_s, 0});  // cut to the period below

  phase::SimulatedSession session = phase::simulate_ankle_session(script, options);
  if (!session.ok) return {{}, "ankle simulator: " + session.message, {}};
  // Exactly one period: cut the final stand, or hold the last (standing) sample.
  const auto n = static_cast<std::size_t>(std::llround(cycle.period_s * kRateHz));
  std::vector<drivers::imu::MotionState> states;
  states.reserve(n);
  for (std::size_t k = 0; k < n; ++k) {
    const phase::ImuSample& s = session.samples[std::min(k, session.samples.size() - 1)];
    drivers::imu::MotionState m;
    m.specific_force_mps2 = s.accel_mps2;
    m.angular_rate_rps = s.gyro_rads;
    m.field_uT = s.field_uT;
    m.temp_c = 31.0;  // a sensor strapped to skin, a little under it
    states.push_back(m);
  }
  std::vector<phase::TruePhase> truth;
  for (phase::TruePhase p : session.phases) {
    if (p.t_start_s >= cycle.period_s) break;
    p.t_end_s = std::min(p.t_end_s, cycle.period_s);
    truth.push_back(p);
  }
  if (!truth.empty()) truth.back().t_end_s = cycle.period_s;  // held standing to the end
  return {drivers::imu::looped_motion(std::move(states), kRateHz), {}, std::move(truth)};
}

drivers::imu::MotionTrajectory athlete_ankle_motion(std::shared_ptr<SimulatedAthlete> athlete) {
  struct Clock {
    std::shared_ptr<SimulatedAthlete> athlete;
    bool set = false;
    double offset_s = 0.0, latest_s = 0.0;  // athlete time - model time; the latest model time
  };
  auto clock = std::make_shared<Clock>(Clock{std::move(athlete)});
  return [clock](double t_s) {
    // The model's accelerometer and magnetometer ask at their own times, a little out of
    // order: only a large step back is a restart.
    if (!clock->set || t_s < clock->latest_s - kClockRestart_s) {
      clock->offset_s = clock->athlete->now_s() - t_s;
      clock->latest_s = t_s;
      clock->set = true;
    }
    clock->latest_s = std::max(clock->latest_s, t_s);
    return clock->athlete->motion_at(t_s + clock->offset_s);
  };
}

}  // namespace physiod::daemon
