// Value types shared by the ankle-IMU simulator and the stair phase detector: one IMU
// sample, the class of one stride and the exercise phase (METHOD.md section 3).
// Pure: Eigen and the standard library only.
#pragma once

#include <Eigen/Dense>
#include <optional>
#include <string_view>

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

// Exercise phase. The numeric values of standing, descending and ascending are the
// identification codes of DESIGN.md (rest = 0, descending = 1, ascending = 2); level
// walking is the detector's fourth class, reported as itself (3), like kinetics::Phase.
enum class ExercisePhase { standing = 0, descending = 1, ascending = 2, level = 3 };
std::string_view to_string(ExercisePhase p);
std::optional<ExercisePhase> parse_exercise_phase(std::string_view name);

// The phase that a run of strides of class c means.
ExercisePhase phase_of(StrideClass c);

}  // namespace physiod::phase
