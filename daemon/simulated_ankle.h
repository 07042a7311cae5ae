// The ankle the simulated IMU wears in physiod --simulate. Two kinds:
//  - athlete_ankle_motion: the closed-loop simulated athlete's (simulated_athlete.h), made
//    online as the athlete obeys the coach; what physiod --simulate uses.
//  - simulated_ankle_motion: the open-loop one, the stair-session ankle simulator
//    (model/phase/ankle_simulator.h) played on a fixed 8-min script (rest 2 min, up 3 min,
//    down 2 min, rest 1 min) and looped; for a device model with no athlete behind it.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "daemon/simulated_athlete.h"
#include "drivers/imu/motion.h"
#include "model/phase/ankle_simulator.h"

namespace physiod::daemon {

struct SimulatedAnkleCycle {
  double stand_s = 120.0;    // standing before the climb
  double ascend_s = 180.0;   // flights up, with landings, for about this long
  double descend_s = 120.0;  // flights down
  double period_s = 480.0;   // the cycle; standing after the descent fills it
};

struct SimulatedAnkleMotion {
  drivers::imu::MotionTrajectory motion;  // empty when the simulator refused the script
  std::string message;
  std::vector<phase::TruePhase> truth;    // the phases of one cycle, from 0 to period_s
};

// One cycle simulated at 200 Hz (about 96 000 states, 7.7 MB) and looped. Takes about a
// second: call it off the startup path.
SimulatedAnkleMotion simulated_ankle_motion(const SimulatedAnkleCycle& cycle = {});

// The athlete's ankle as the ICM-20948 model's motion. The model's clock (s since its
// stream opened) is put on the athlete's (now_s()) at the first call, and again when it
// restarts (a reopened stream counts from 0 again: a call more than kClockRestart_s before
// the latest). The athlete's rate must be 1: the model samples at the chip's own rate, and
// a faster athlete would walk faster strides, not the same strides sooner.
drivers::imu::MotionTrajectory athlete_ankle_motion(std::shared_ptr<SimulatedAthlete> athlete);
inline constexpr double kClockRestart_s = 1.0;

}  // namespace physiod::daemon
