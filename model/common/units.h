// Physical constants and unit factors, once for the whole tree (drivers, model, daemon).
// Units are in the names. Pure: constexpr values only.
#pragma once

#include <numbers>

namespace physiod {

// Standard acceleration of gravity (3rd CGPM, 1901): the m/s^2 of one "g", the unit of
// the accelerometer's datasheet sensitivity (ICM-20948 DS-000189 section 3.2) and the
// reference when no location gives a normal gravity (model/geomag/gravity.h).
inline constexpr double kStandardGravity_mps2 = 9.80665;

// Angles: radians per degree and degrees per radian.
inline constexpr double kRadPerDeg = std::numbers::pi / 180.0;
inline constexpr double kDegPerRad = 180.0 / std::numbers::pi;

}  // namespace physiod
