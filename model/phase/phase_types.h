// Value types shared by the ankle-IMU simulator and the stair phase detector: one IMU
// sample and the class of one stride (METHOD.md section 3); the exercise phase itself is
// model/common/exercise_phase.h.
// Pure: Eigen and the standard library only.
#pragma once

#include <Eigen/Dense>
#include <string_view>

#include "model/common/exercise_phase.h"

namespace physiod::phase {

// One 9-axis sample in the sensor's body frame.
struct ImuSample {
  double t_s = 0.0;                               // seconds from session start
  Eigen::Vector3d accel_mps2 = Eigen::Vector3d::Zero();  // specific force, gravity included (at rest ~ +g "up")
  Eigen::Vector3d gyro_rads = Eigen::Vector3d::Zero();   // angular rate
  Eigen::Vector3d field_uT = Eigen::Vector3d::Zero();    // magnetic field (optional: zero when absent)
};

// A stride by its height change (METHOD.md: clearly positive = ascent, clearly negative =
// descent, near zero = level).
enum class StrideClass { level, ascent, descent };
std::string_view to_string(StrideClass c);

// The phase that a run of strides of class c means.
ExercisePhase phase_of(StrideClass c);

}  // namespace physiod::phase
