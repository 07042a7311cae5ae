// The guided calibration state machine (see guided_procedure.h for the states, what is
// checked and why).
#include "model/calibration/guided_procedure.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "model/calibration/design.h"
#include "model/common/units.h"

namespace physiod::calibration {
namespace {

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double na = a.norm(), nb = b.norm();
  if (!(na > 0.0) || !(nb > 0.0)) return 180.0;
  return std::acos(std::clamp(a.dot(b) / (na * nb), -1.0, 1.0)) / kRadPerDeg;
}

// Into (-180, 180].
double wrap_deg(double a) {
  a = std::fmod(a, 360.0);
  if (a > 180.0) a -= 360.0;
  if (a <= -180.0) a += 360.0;
  return a;
}

std::string non_finite_reason(const RawSample& s) {
  if (!std::isfinite(s.t_s)) return "time stamp not finite";
  if (!s.accel.allFinite()) return "accelerometer reading not finite";
  if (!s.mag.allFinite()) return "magnetometer reading missing or not finite";
  return "gyroscope reading not finite";
}

bool succeeded(const CalibrationResult& r) { return r.status == Status::ok || r.status == Status::fallback; }

}  // namespace

GuidedProcedure::GuidedProcedure(GuidedOptions options)
    : options_(std::move(options)),
      monitor_(options_.stillness),
      taken_(options_.poses.poses.size()),
      skipped_(options_.poses.poses.size(), false),
      coverage_grid_(fibonacci_sphere(kCoverageGridPoints)) {
  progress_.total = static_cast<int>(options_.poses.poses.size());
  if (options_.poses.poses.empty()) {
    progress_.state = ProcedureState::failed;
    progress_.message = "no poses to take";
    return;
  }
  set_target(0);
}

void GuidedProcedure::set_target(int pose) {
  progress_.pose = pose;
  if (pose < 0) {
    progress_.target_heading_deg.reset();
    progress_.target_text.clear();
    return;
  }
  const Pose& p = options_.poses.poses[static_cast<std::size_t>(pose)];
  progress_.target_up = p.up.normalized();
  progress_.target_heading_deg = p.heading_deg;
  progress_.target_text = "pose " + std::to_string(pose + 1) + " of " + std::to_string(progress_.total) + ": " +
                          describe_pose(p);
}

void GuidedProcedure::advance() {
  const int n = progress_.total;
  const int from = std::max(progress_.pose, 0);
  for (int k = 1; k <= n; ++k) {
    const int i = (from + k) % n;
    if (!taken_[static_cast<std::size_t>(i)] && !skipped_[static_cast<std::size_t>(i)]) {
      set_target(i);
      return;
    }
  }
  set_target(-1);
}

void GuidedProcedure::event(EventKind kind, double t_s, int pose, std::string reason) {
  ProcedureEvent e;
  e.kind = kind;
  e.sequence = progress_.last_event.sequence + 1;
  e.t_s = t_s;
  e.pose = pose;
  e.reason = std::move(reason);
  progress_.last_event = std::move(e);
}

void GuidedProcedure::update_coverage() {
  std::vector<Eigen::Vector3d> ups;
  for (const auto& o : taken_)
    if (o) ups.push_back(o->accel.normalized());
  progress_.accepted = static_cast<int>(ups.size());
  progress_.skipped = static_cast<int>(std::count(skipped_.begin(), skipped_.end(), true));
  const double c = std::cos(options_.coverage_angle_deg * kRadPerDeg);
  int covered = 0;
  for (const Eigen::Vector3d& g : coverage_grid_)
    covered += std::any_of(ups.begin(), ups.end(), [&](const Eigen::Vector3d& u) { return g.dot(u) >= c; });
  progress_.coverage = static_cast<double>(covered) / static_cast<double>(coverage_grid_.size());
}

int GuidedProcedure::nearest_taken(const Eigen::Vector3d& up, double& angle) const {
  int best = -1;
  angle = 180.0;
  for (std::size_t i = 0; i < taken_.size(); ++i) {
    if (!taken_[i]) continue;
    const double a = angle_deg(up, taken_[i]->accel);
    if (a < angle) {
      angle = a;
      best = static_cast<int>(i);
    }
  }
  return best;
}

Progress GuidedProcedure::feed(const RawSample& s) {
  if (progress_.state == ProcedureState::done || progress_.state == ProcedureState::failed) return progress_;
  if (progress_.state == ProcedureState::computing) return compute();
  if (progress_.state == ProcedureState::pose_accepted || progress_.state == ProcedureState::pose_refused)
    progress_.state = ProcedureState::waiting_for_pose;

  if (std::isfinite(s.t_s)) last_t_s_ = s.t_s;
  if (!is_finite(s)) {
    // Refused before the monitor sees it: the window, the hold and its means stay as they were.
    event(EventKind::sample_refused, s.t_s, progress_.pose, non_finite_reason(s));
    return progress_;
  }
  const StillnessReport r = monitor_.feed(s);
  progress_.still = r.still;
  progress_.angle_to_go_deg = angle_deg(s.accel, progress_.target_up);
  progress_.heading_to_go_deg.reset();
  std::optional<double> heading_now;
  if (progress_.target_heading_deg) {
    heading_now = heading_from_vectors(s.accel, s.mag);
    if (heading_now) progress_.heading_to_go_deg = wrap_deg(*progress_.target_heading_deg - *heading_now / kRadPerDeg);
  }
  progress_.state = ProcedureState::waiting_for_pose;
  progress_.hold_progress = 0.0;

  if (!r.still) {
    if (hold_at_target_ && !hold_refused_) {
      progress_.state = ProcedureState::pose_refused;
      event(EventKind::pose_refused, s.t_s, progress_.pose, "moved during the hold");
    }
    hold_at_target_ = false;
    hold_refused_ = false;
    just_accepted_ = -1;
    return progress_;
  }

  const Eigen::Vector3d mean_up = r.mean_accel.normalized();
  bool at_target = angle_deg(mean_up, progress_.target_up) <= options_.angle_tolerance_deg;
  if (at_target && options_.enforce_heading && progress_.target_heading_deg) {
    const std::optional<double> h = heading_from_vectors(r.mean_accel, r.mean_mag);
    at_target = h && std::abs(wrap_deg(*progress_.target_heading_deg - *h / kRadPerDeg)) <= options_.heading_tolerance_deg;
  }
  double taken_angle = 180.0;
  const int taken = nearest_taken(mean_up, taken_angle);
  // Still where the last pose was accepted, not having moved since: no news, no refusal.
  const bool duplicate = taken >= 0 && taken != just_accepted_ && taken_angle < options_.duplicate_angle_deg;
  if (r.hold_progress >= 1.0 && duplicate && !hold_refused_) {
    hold_refused_ = true;
    progress_.state = ProcedureState::pose_refused;
    event(EventKind::pose_refused, s.t_s, progress_.pose,
          "pose already taken: " + std::to_string(std::lround(taken_angle)) + " deg from pose " +
              std::to_string(taken + 1));
    return progress_;
  }
  if (!at_target || hold_refused_) return progress_;

  hold_at_target_ = true;
  progress_.state = ProcedureState::holding;
  progress_.hold_progress = r.hold_progress;
  if (r.hold_progress < 1.0) return progress_;

  // Accepted: the hold's means, then a fresh start for the next pose.
  const int pose = progress_.pose;
  const Observation o = monitor_.hold_observation();
  taken_[static_cast<std::size_t>(pose)] = o;
  event(EventKind::pose_accepted, s.t_s, pose, "");
  progress_.last_event.observation = o;
  progress_.last_event.angle_deg = angle_deg(o.accel, progress_.target_up);
  monitor_.restart();
  hold_at_target_ = false;
  hold_refused_ = false;
  just_accepted_ = pose;
  update_coverage();
  advance();
  progress_.hold_progress = 0.0;
  progress_.state = progress_.pose < 0 ? ProcedureState::computing : ProcedureState::pose_accepted;
  return progress_;
}

Progress GuidedProcedure::skip() {
  if (progress_.pose < 0 || progress_.state == ProcedureState::done || progress_.state == ProcedureState::failed)
    return progress_;
  const int pose = progress_.pose;
  skipped_[static_cast<std::size_t>(pose)] = true;
  event(EventKind::pose_skipped, last_t_s_, pose, "");
  monitor_.restart();
  hold_at_target_ = false;
  hold_refused_ = false;
  update_coverage();
  advance();
  progress_.hold_progress = 0.0;
  progress_.state = progress_.pose < 0 ? ProcedureState::computing : ProcedureState::waiting_for_pose;
  return progress_;
}

Progress GuidedProcedure::retry(int pose) {
  if (pose < 0 || pose >= progress_.total) {
    progress_.message = "no pose " + std::to_string(pose + 1) + " (there are " + std::to_string(progress_.total) + ")";
    return progress_;
  }
  taken_[static_cast<std::size_t>(pose)].reset();
  skipped_[static_cast<std::size_t>(pose)] = false;
  event(EventKind::pose_retried, last_t_s_, pose, "");
  monitor_.restart();
  hold_at_target_ = false;
  hold_refused_ = false;
  update_coverage();
  set_target(pose);
  progress_.accel.reset();
  progress_.mag.reset();
  progress_.message.clear();
  progress_.hold_progress = 0.0;
  progress_.state = ProcedureState::waiting_for_pose;
  return progress_;
}

Progress GuidedProcedure::finish() {
  if (progress_.state == ProcedureState::done || progress_.state == ProcedureState::failed) return progress_;
  return compute();
}

Progress GuidedProcedure::compute() {
  std::vector<Observation> obs;
  for (const auto& o : taken_)
    if (o) obs.push_back(*o);
  progress_.hold_progress = 0.0;
  if (obs.empty()) {
    progress_.state = ProcedureState::failed;
    progress_.message = "no pose taken";
    return progress_;
  }
  const auto with_units = [this](const std::string& units) {
    CalibrateOptions o = options_.calibrate;
    if (!units.empty()) o.raw_units = units;
    return o;
  };
  progress_.accel =
      calibrate_accelerometer(obs, options_.reference, options_.accel_method, with_units(options_.accel_raw_units));
  if (!succeeded(*progress_.accel)) {
    progress_.state = ProcedureState::failed;
    progress_.message = "accelerometer calibration: " + progress_.accel->message;
    return progress_;
  }
  progress_.mag = calibrate_magnetometer(obs, progress_.accel->calibration, options_.reference, options_.mag_method,
                                         nullptr, with_units(options_.mag_raw_units));
  if (!succeeded(*progress_.mag)) {
    progress_.state = ProcedureState::failed;
    progress_.message = "magnetometer calibration: " + progress_.mag->message;
    return progress_;
  }
  progress_.state = ProcedureState::done;
  progress_.message.clear();
  return progress_;
}

}  // namespace physiod::calibration
