// Calibration poses and the pose sets of the guided calibration (METHOD.md section 1,
// "Experimental design"; seed 2.2.2, 3.3.1 and Fig. 3.3): the 12-pose icosahedron design
// with a heading for each pose, the 6 axis-aligned poses, and pose sets built from numbers.
//
// Frames. The local level frame is east-north-up with north = MAGNETIC north: x east,
// y north, z up. There the gravity reaction (what an accelerometer at rest reads) is
// +g (0, 0, 1) and the geomagnetic field is F (0, cos I, -sin I), I the inclination (dip,
// positive when the field points below the horizontal). A pose is the rotation R of the
// sensor frame relative to the level frame: v_level = R v_sensor. It is given by
//   - up: the up direction seen in the sensor frame, u = R^T (0, 0, 1), a unit vector
//     (the direction an accelerometer at rest reads; the face pointing down is the one
//     whose outward normal is closest to -u), and
//   - heading (optional: a magnitude calibration only needs the up direction): how the
//     operator turns the device about the vertical. The reference axis is the sensor's +x
//     axis, or +y when +x is within 20 deg of the vertical (its elevation above
//     kMaxReferenceElevationDeg = 70 deg), because the horizontal projection of a nearly
//     vertical axis is too short to aim. The heading is the azimuth of the horizontal
//     projection of the reference axis, in degrees clockwise from magnetic north (0 = the
//     axis points north, 90 = east): "turn until +x points to magnetic north + heading".
// Angles are in degrees in the pose description and the options, radians inside formulas.
#pragma once

#include <Eigen/Dense>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "model/calibration/calibration_types.h"

namespace physiod::calibration {

// Above this elevation the +x axis is too close to the vertical to aim; +y is used.
inline constexpr double kMaxReferenceElevationDeg = 70.0;

struct Pose {
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();  // unit, sensor frame
  std::optional<double> heading_deg;              // of the reference axis, clockwise from magnetic north
};

enum class ReferenceAxis { x, y };
// +x, or +y when +x is more than kMaxReferenceElevationDeg above or below the horizon.
ReferenceAxis reference_axis(const Eigen::Vector3d& up);
std::string_view to_string(ReferenceAxis a);  // "+x" / "+y"

// R (sensor to level) of the pose with unit up direction `up` whose reference axis has the
// given heading (radians clockwise from magnetic north).
Eigen::Matrix3d sensor_to_level(const Eigen::Vector3d& up, double heading_rad);
// The unit geomagnetic field direction in the sensor frame: R^T (0, cos I, -sin I).
Eigen::Vector3d field_direction_in_sensor(const Eigen::Matrix3d& sensor_to_level, double inclination_rad);
// The heading (radians clockwise from magnetic north, in [0, 2 pi)) of the reference axis
// of the pose in which an accelerometer reads `accel` and a magnetometer `field` (any
// scale; both in the sensor frame): north is the part of the field perpendicular to up.
// nullopt when the field is (nearly) vertical or either vector is zero or not finite.
std::optional<double> heading_from_vectors(const Eigen::Vector3d& accel, const Eigen::Vector3d& field);

// Elevation of each sensor axis above the horizontal (degrees, asin(u_k)).
Eigen::Vector3d axis_elevations_deg(const Eigen::Vector3d& up);
// "-z face down; z axis 58 deg up, y axis 32 deg up, x axis level" (rounded degrees).
std::string describe_orientation(const Eigen::Vector3d& up);
// The orientation and, with a heading: "; turn until the +x axis points 40 deg clockwise
// from magnetic north (seen from above)".
std::string describe_pose(const Pose& pose);

struct PoseSet {
  std::string name;
  std::vector<Pose> poses;
};

// The 12 icosahedron vertices (normalised cyclic permutations of (0, +-1, +-phi), phi the
// golden ratio), as up directions in this fixed order:
//   (0, +-1, +-phi), (+-1, +-phi, 0), (+-phi, 0, +-1), the signs (+,+), (+,-), (-,+), (-,-).
std::vector<Eigen::Vector3d> icosahedron_directions();
// The 6 axis directions +x, -x, +y, -y, +z, -z.
std::vector<Eigen::Vector3d> octahedron_directions();

// The icosahedron poses with the stored headings kIcosahedronHeadingsDeg (pose_set.cpp says
// how they were found: they maximise the ical9 D-criterion at I = 60 deg).
PoseSet icosahedron_pose_set();
// The 6 axis-aligned poses, heading 0 each.
PoseSet octahedron_pose_set();

struct PoseSetBuild {
  Status status = Status::invalid_input;  // ok or invalid_input
  std::string message;
  PoseSet set;
};
// A pose set from numbers (e.g. the rows of `physio design --poses FILE`): up vectors of
// any non-zero length (normalised here) and either no headings or one per pose (degrees).
PoseSetBuild make_pose_set(std::string name, std::span<const Eigen::Vector3d> ups,
                           std::span<const double> headings_deg = {});

}  // namespace physiod::calibration
