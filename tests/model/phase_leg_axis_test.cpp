// The leg's rotation axis, up at rest and the mount (model/phase/leg_axis.h) on simulated
// sessions with the sensor turned every way about the leg, upside down included (issue 16:
// found by the axis search, not an error), a recording with no walking (no stride, no
// axis), and the mount's decision rule.
// Seeds: std::mt19937 seed 4242 for the simulator in every case (the orientation is set,
// not drawn).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "model/phase/ankle_simulator.h"
#include "model/phase/leg_axis.h"
#include "model/phase/phase_detector.h"

namespace physiod::phase {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

Eigen::Matrix3d mount_matrix(double roll_deg, double pitch_deg, double yaw_deg) {
  // As the simulator builds it: Rz(yaw) Ry(pitch) Rx(roll), sensor frame to shank frame.
  return (Eigen::AngleAxisd(yaw_deg * kDeg, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch_deg * kDeg, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll_deg * kDeg, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) / kDeg;
}

TEST(PhaseLegAxis, FoundWhateverTheMountOrientation) {
  struct Orientation {
    const char* name;
    double roll_deg, pitch_deg, yaw_deg;
  };
  const Orientation cases[] = {{"as strapped", 5.0, -8.0, 10.0},
                               {"upside down", 180.0, 0.0, 0.0},
                               {"turned 90 about the leg", 0.0, 0.0, 90.0},
                               {"turned 180 and tilted", 12.0, -15.0, 180.0},
                               {"inside of the leg, upside down", 180.0, 10.0, -90.0}};
  std::optional<double> sign;  // of the axis along the shank's mediolateral (y) axis
  for (const Orientation& c : cases) {
    AnkleSimulatorOptions o;
    o.seed = 4242;
    o.mount_roll_deg = c.roll_deg, o.mount_pitch_deg = c.pitch_deg, o.mount_yaw_deg = c.yaw_deg;
    const SimulatedSession sim = simulate_ankle_session(stair_session_script(2, 6), o);
    ASSERT_TRUE(sim.ok) << sim.message;
    PhaseDetectorOptions d;
    d.rate_hz = o.rate_hz;
    const PhaseTrack track = detect_phases(sim.samples, d);
    ASSERT_TRUE(track.ok) << track.message;
    ASSERT_TRUE(track.leg.found) << c.name;
    // Back in the shank frame (x forward, y left, z up the shank): the axis is +-y, up is z.
    const Eigen::Matrix3d m = mount_matrix(c.roll_deg, c.pitch_deg, c.yaw_deg);
    const Eigen::Vector3d axis_shank = m * track.leg.axis, up_shank = m * track.leg.up;
    const double axis_err = std::min(angle_deg(axis_shank, Eigen::Vector3d::UnitY()),
                                     angle_deg(axis_shank, -Eigen::Vector3d::UnitY()));
    const double up_err = angle_deg(up_shank, Eigen::Vector3d::UnitZ());
    std::printf("[ measured ] %s: axis (sensor) %+.2f %+.2f %+.2f share %.2f, %.1f deg from the mediolateral axis; "
                "up %.1f deg off; axis-up %.1f deg; mount %s\n",
                c.name, track.leg.axis.x(), track.leg.axis.y(), track.leg.axis.z(), track.leg.axis_share, axis_err,
                up_err, track.leg.axis_up_deg, std::string(to_string(track.mount)).c_str());
    // 10 degrees: the simulated shank also rolls 4 degrees in stance and the swing is not
    // purely sagittal at the turns; up: the shank stands upright at rest (bias 0.05 m/s^2).
    EXPECT_LT(axis_err, 10.0) << c.name;
    EXPECT_LT(up_err, 2.0) << c.name;
    // The session turns 180 degrees on each landing (2 strides in 8): share 0.70 measured;
    // the real foot recordings, straight or one staircase, give 0.80-0.91.
    EXPECT_GT(track.leg.axis_share, 0.6) << c.name;
    // The sign follows the leg, not the sensor.
    if (!sign) sign = axis_shank.y() > 0 ? 1.0 : -1.0;
    EXPECT_GT(*sign * axis_shank.y(), 0.0) << c.name << ": the axis sign follows the sensor";
    EXPECT_EQ(track.mount, Mount::shank) << c.name;  // the simulated ankle turns ~0.7 rad/s in stance
  }
}

TEST(PhaseLegAxis, NoWalkingGivesNoStrideAndNoAxis) {
  // Seed 4242: 60 s standing (sway-free, sensor noise and bias only): no stride invented,
  // rest throughout, no rotation axis (no swing seen), up found.
  AnkleSimulatorOptions o;
  o.seed = 4242;
  const SimulatedSession sim = simulate_ankle_session({{SegmentKind::stand, 60.0, 0}}, o);
  ASSERT_TRUE(sim.ok) << sim.message;
  PhaseDetectorOptions d;
  d.rate_hz = o.rate_hz;
  const PhaseTrack track = detect_phases(sim.samples, d);
  ASSERT_TRUE(track.ok);
  EXPECT_TRUE(track.strides.empty());
  EXPECT_EQ(track.counters.strides_discarded, 0);
  ASSERT_EQ(track.segments.size(), 1u);
  EXPECT_EQ(track.segments[0].phase, ExercisePhase::rest);
  EXPECT_FALSE(track.leg.found);
  EXPECT_EQ(track.leg.active_samples, 0);
  EXPECT_GT(track.leg.rest_samples, 10000);
  EXPECT_EQ(track.mount, Mount::automatic);
}

TEST(PhaseLegAxis, MountRule) {
  EXPECT_EQ(classify_mount({}), Mount::automatic);
  EXPECT_EQ(classify_mount({0.05, 0.06}), Mount::automatic);  // fewer than 3 strides
  EXPECT_EQ(classify_mount({0.05, 0.9, 0.06}), Mount::foot);  // the median decides
  EXPECT_EQ(classify_mount({0.5, 0.05, 0.7}), Mount::shank);
  EXPECT_EQ(parse_mount("shank"), Mount::shank);
  EXPECT_EQ(parse_mount("auto"), Mount::automatic);
  EXPECT_FALSE(parse_mount("knee"));
  EXPECT_TRUE(validate(LegAxisOptions{}).empty());
  LegAxisOptions bad;
  bad.memory_s = 0.0;
  EXPECT_NE(validate(bad).find("memory_s"), std::string::npos);
}

}  // namespace
}  // namespace physiod::phase
