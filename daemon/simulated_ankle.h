// The ankle the simulated IMU wears in physiod --simulate: the stair-session ankle
// simulator (model/phase/ankle_simulator.h) played on a script that follows the simulated
// gas analyser's schedule (daemon.cpp: rest 2 min, up 3 min, down 2 min, rest 1 min,
// repeating every 8 min), so the ICM-20948 model is fed the motion of the session whose
// breaths the analyser sends.
#pragma once

#include <string>
#include <vector>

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

}  // namespace physiod::daemon
