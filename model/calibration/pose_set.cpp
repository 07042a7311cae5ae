// Calibration poses and pose sets (see pose_set.h for the frames and the heading rule).
#include "model/calibration/pose_set.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <sstream>

#include "model/common/units.h"

namespace physiod::calibration {
namespace {

// Headings of the 12 icosahedron poses, in the order of icosahedron_directions(), degrees
// clockwise from magnetic north. Found once, offline, by coordinate descent over headings on
// a 5-deg grid (from headings 30 deg * i, sweeping the poses in order until a sweep changes
// nothing) on the sum log det M(ical12) / 12 + log det M(ical9) / 9 at I = 60 deg, M the
// information matrix of each I-Calibration model at G = I, o = 0 (design.h for ical9; for
// ical12 the rows u_r m_c and u_r). Why both: with 12 poses ical12 (12 parameters, the one
// that absorbs a rotation between the two sensors' frames, and the start of the combined
// fit) is exactly determined, and headings chosen for ical9 alone (D-efficiency 0.992) leave
// it nearly singular (condition number 2.4e3, 108 at headings 30 deg * i); these give
// condition number 3.1 (6.9 at I = 20 deg, 5.7 at 75 deg) for an ical9 D-efficiency of 0.90.
// tests/model/calibration_design_test.cpp checks both figures.
constexpr std::array<double, 12> kIcosahedronHeadingsDeg = {190, 10, 15, 195, 100, 105, 280, 285, 285, 280, 100, 105};

Eigen::Vector3d axis(int k) { return Eigen::Vector3d::Unit(k); }

}  // namespace

ReferenceAxis reference_axis(const Eigen::Vector3d& up) {
  return std::abs(up.normalized().x()) > std::sin(kMaxReferenceElevationDeg * kRadPerDeg) ? ReferenceAxis::y
                                                                                   : ReferenceAxis::x;
}

std::string_view to_string(ReferenceAxis a) { return a == ReferenceAxis::x ? "+x" : "+y"; }

Eigen::Matrix3d sensor_to_level(const Eigen::Vector3d& up, double heading_rad) {
  // Two orthonormal frames that R maps onto each other: in the sensor frame (u, a_perp,
  // u x a_perp) with a_perp the reference axis made perpendicular to up; in the level frame
  // (up, the horizontal direction of the heading, their cross product).
  const Eigen::Vector3d u = up.normalized();
  const Eigen::Vector3d a = axis(reference_axis(u) == ReferenceAxis::x ? 0 : 1);
  const Eigen::Vector3d a_perp = (a - a.dot(u) * u).normalized();
  Eigen::Matrix3d sensor, level;
  sensor.col(0) = u;
  sensor.col(1) = a_perp;
  sensor.col(2) = u.cross(a_perp);
  const Eigen::Vector3d h(std::sin(heading_rad), std::cos(heading_rad), 0.0);  // east, north
  level.col(0) = Eigen::Vector3d::UnitZ();
  level.col(1) = h;
  level.col(2) = Eigen::Vector3d::UnitZ().cross(h);
  return level * sensor.transpose();
}

Eigen::Vector3d field_direction_in_sensor(const Eigen::Matrix3d& r, double inclination_rad) {
  return r.transpose() * Eigen::Vector3d(0.0, std::cos(inclination_rad), -std::sin(inclination_rad));
}

std::optional<double> heading_from_vectors(const Eigen::Vector3d& accel, const Eigen::Vector3d& field) {
  if (!accel.allFinite() || !field.allFinite() || accel.norm() == 0.0 || field.norm() == 0.0) return std::nullopt;
  const Eigen::Vector3d u = accel.normalized(), f = field.normalized();
  const Eigen::Vector3d north_raw = f - f.dot(u) * u;
  // Within ~0.6 deg of the vertical the horizontal part is too small to name a north.
  if (north_raw.norm() < 1e-2) return std::nullopt;
  const Eigen::Vector3d north = north_raw.normalized(), east = north.cross(u);
  const Eigen::Vector3d a = axis(reference_axis(u) == ReferenceAxis::x ? 0 : 1);
  double h = std::atan2(a.dot(east), a.dot(north));
  if (h < 0.0) h += 2.0 * std::numbers::pi;
  return h;
}

Eigen::Vector3d axis_elevations_deg(const Eigen::Vector3d& up) {
  const Eigen::Vector3d u = up.normalized();
  Eigen::Vector3d e;
  for (int k = 0; k < 3; ++k) e(k) = std::asin(std::clamp(u(k), -1.0, 1.0)) / kRadPerDeg;
  return e;
}

std::string describe_orientation(const Eigen::Vector3d& up) {
  static constexpr std::array<char, 3> kName = {'x', 'y', 'z'};
  const Eigen::Vector3d u = up.normalized();
  const Eigen::Vector3d e = axis_elevations_deg(u);
  int down = 0;
  for (int k = 1; k < 3; ++k)
    if (std::abs(u(k)) > std::abs(u(down))) down = k;
  std::ostringstream s;
  // The most downward face: the one whose outward normal is closest to -up.
  s << (u(down) > 0.0 ? '-' : '+') << kName[static_cast<std::size_t>(down)] << " face down;";
  // Axes listed from the most to the least inclined.
  std::array<int, 3> order = {0, 1, 2};
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return std::abs(e(a)) > std::abs(e(b)); });
  for (std::size_t i = 0; i < 3; ++i) {
    const int k = order[i];
    const long deg = std::lround(std::abs(e(k)));
    s << (i == 0 ? " " : ", ") << kName[static_cast<std::size_t>(k)] << " axis ";
    if (deg == 0) s << "level";
    else s << deg << " deg " << (e(k) > 0.0 ? "up" : "down");
  }
  return s.str();
}

std::string describe_pose(const Pose& pose) {
  std::string s = describe_orientation(pose.up);
  if (pose.heading_deg) {
    std::ostringstream h;
    h << "; turn until the " << to_string(reference_axis(pose.up)) << " axis points " << std::lround(*pose.heading_deg)
      << " deg clockwise from magnetic north (seen from above)";
    s += h.str();
  }
  return s;
}

std::vector<Eigen::Vector3d> icosahedron_directions() {
  const double phi = std::numbers::phi;
  static constexpr std::array<std::array<double, 2>, 4> kSigns = {{{1, 1}, {1, -1}, {-1, 1}, {-1, -1}}};
  std::vector<Eigen::Vector3d> v;
  v.reserve(12);
  for (const auto& s : kSigns) v.push_back(Eigen::Vector3d(0.0, s[0], s[1] * phi).normalized());
  for (const auto& s : kSigns) v.push_back(Eigen::Vector3d(s[0], s[1] * phi, 0.0).normalized());
  for (const auto& s : kSigns) v.push_back(Eigen::Vector3d(s[0] * phi, 0.0, s[1]).normalized());
  return v;
}

std::vector<Eigen::Vector3d> octahedron_directions() {
  std::vector<Eigen::Vector3d> v;
  for (int k = 0; k < 3; ++k) {
    v.push_back(axis(k));
    v.push_back(-axis(k));
  }
  return v;
}

PoseSet icosahedron_pose_set() {
  PoseSet set{"icosahedron", {}};
  const std::vector<Eigen::Vector3d> d = icosahedron_directions();
  for (std::size_t i = 0; i < d.size(); ++i) set.poses.push_back({d[i], kIcosahedronHeadingsDeg[i]});
  return set;
}

PoseSet octahedron_pose_set() {
  PoseSet set{"octahedron", {}};
  for (const Eigen::Vector3d& d : octahedron_directions()) set.poses.push_back({d, 0.0});
  return set;
}

PoseSetBuild make_pose_set(std::string name, std::span<const Eigen::Vector3d> ups,
                           std::span<const double> headings_deg) {
  PoseSetBuild b;
  b.set.name = std::move(name);
  if (ups.empty()) {
    b.message = "no poses";
    return b;
  }
  if (!headings_deg.empty() && headings_deg.size() != ups.size()) {
    b.message = std::to_string(headings_deg.size()) + " headings for " + std::to_string(ups.size()) +
                " poses: give a heading for every pose or for none";
    return b;
  }
  for (std::size_t i = 0; i < ups.size(); ++i) {
    const double n = ups[i].norm();
    if (!ups[i].allFinite() || !(n > 1e-12)) {
      b.message = "pose " + std::to_string(i + 1) + ": the up vector is zero or not finite";
      b.set.poses.clear();
      return b;
    }
    Pose p{ups[i] / n, std::nullopt};
    if (!headings_deg.empty()) {
      if (!std::isfinite(headings_deg[i])) {
        b.message = "pose " + std::to_string(i + 1) + ": the heading is not finite";
        b.set.poses.clear();
        return b;
      }
      p.heading_deg = headings_deg[i];
    }
    b.set.poses.push_back(p);
  }
  b.status = Status::ok;
  return b;
}

}  // namespace physiod::calibration
