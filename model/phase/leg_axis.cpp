// The leg's rotation axis, up at rest and the mount (leg_axis.h).
#include "model/phase/leg_axis.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace physiod::phase {

std::string_view to_string(Mount m) {
  switch (m) {
    case Mount::automatic: return "auto";
    case Mount::foot: return "foot";
    case Mount::shank: return "shank";
  }
  return "?";
}

std::optional<Mount> parse_mount(std::string_view name) {
  for (Mount m : {Mount::automatic, Mount::foot, Mount::shank})
    if (name == to_string(m)) return m;
  return std::nullopt;
}

namespace {
bool positive(double v) { return v > 0 && std::isfinite(v); }
}  // namespace

std::string validate(const LegAxisOptions& o) {
  if (!positive(o.gravity_mps2)) return "gravity_mps2 must be positive";
  if (!positive(o.active_rate_rads)) return "active_rate_rads must be positive";
  if (!positive(o.memory_s)) return "memory_s must be positive";
  if (!positive(o.rest_rate_rads)) return "rest_rate_rads must be positive";
  if (!positive(o.rest_accel_mps2)) return "rest_accel_mps2 must be positive";
  return {};
}

void LegAxisSearch::feed(const ImuSample& s) {
  if (!std::isfinite(s.t_s) || !s.gyro_rads.allFinite() || !s.accel_mps2.allFinite()) return;
  if (have_previous_ && !(s.t_s > previous_t_s_)) return;
  const double dt = have_previous_ ? s.t_s - previous_t_s_ : 0.0;
  previous_t_s_ = s.t_s;
  have_previous_ = true;
  const Eigen::Vector3d& w = s.gyro_rads;
  const double rate = w.norm();
  if (rate > options_.active_rate_rads) {
    // Forgetting by elapsed time, so the memory is in seconds at any sample rate.
    const double keep = std::exp(-dt / options_.memory_s);
    second_ = keep * second_ + w * w.transpose();
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        for (int k = 0; k < 3; ++k) {
          double& t = third_[static_cast<std::size_t>(9 * i + 3 * j + k)];
          t = keep * t + w(i) * w(j) * w(k);
        }
    ++active_;
  } else if (rate < options_.rest_rate_rads &&
             std::abs(s.accel_mps2.norm() - options_.gravity_mps2) < options_.rest_accel_mps2) {
    rest_sum_ += s.accel_mps2;
    ++rest_;
  }
}

LegAxis LegAxisSearch::result() const {
  LegAxis r;
  r.active_samples = active_;
  r.rest_samples = rest_;
  if (rest_ > 0) r.up = rest_sum_.normalized();
  if (active_ > 0) {
    // With up known, the axis is sought in the plane perpendicular to it: the flexion axes
    // of the ankle and knee are horizontal when the leg stands, and rotations about the
    // leg's own long axis (the turns of a landing, the shank's inner rotation) are not the
    // gait's. The share stays that of the whole motion.
    const Eigen::Matrix3d p = rest_ > 0 ? Eigen::Matrix3d(Eigen::Matrix3d::Identity() - r.up * r.up.transpose())
                                        : Eigen::Matrix3d::Identity();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(p * second_ * p);
    // Eigenvalues ascending: the last is the main axis.
    Eigen::Vector3d a = eig.eigenvectors().col(2);
    const double trace = second_.trace();
    r.axis_share = trace > 0.0 ? a.dot(second_ * a) / trace : 0.0;
    double cube = 0.0;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        for (int k = 0; k < 3; ++k) cube += third_[static_cast<std::size_t>(9 * i + 3 * j + k)] * a(i) * a(j) * a(k);
    if (cube < 0.0) a = -a;
    r.axis = a;
  }
  r.found = active_ > 0 && rest_ > 0;
  if (r.found) r.axis_up_deg = std::acos(std::clamp(r.axis.dot(r.up), -1.0, 1.0)) * 180.0 / std::numbers::pi;
  return r;
}

Mount classify_mount(const std::vector<double>& stance_rates_rads, const MountOptions& options) {
  if (static_cast<int>(stance_rates_rads.size()) < options.min_strides) return Mount::automatic;
  std::vector<double> v = stance_rates_rads;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid < options.foot_rate_rads ? Mount::foot : Mount::shank;
}

}  // namespace physiod::phase
