// The guided calibration of issue 5: an explicit state machine fed with raw IMU samples that
// leads the operator through a pose set (default: the 12-pose icosahedron with its headings,
// pose_set.h; METHOD.md section 1 "Experimental design"), takes the mean raw vectors of each
// pose over a still hold (stillness.h), and at the end calibrates the accelerometer
// (magnitude9 by default) and then the magnetometer (auto by default) with the calibrated
// accelerometer (calibrate.h).
//
// For every sample the procedure reports where the operator is:
//   - the target pose (index, up direction, heading, the text of describe_pose) and the
//     angle still to go: between the up direction the raw accelerometer reads now and the
//     target's (raw directions are good to a few degrees before calibration: scale errors
//     of a few % and offsets of ~0.1 g tilt them by ~1-5 deg, inside the tolerance);
//   - the hold progress, 0..1, towards hold_s of stillness within angle_tolerance_deg of the
//     target (the tolerance is judged on the hold's mean up direction);
//   - the heading still to go, advisory only: before calibration the heading from the raw
//     magnetometer is unreliable (a hard-iron offset can rival the earth's field and turn
//     it by tens of degrees), so by default it is shown, not checked; enforce_heading makes
//     it a condition with the wide heading_tolerance_deg;
//   - the last event: a pose accepted (with the mean raw vectors), a pose refused with the
//     reason ("moved during the hold", "pose already taken: 8 deg from pose 3"), a sample
//     refused ("magnetometer reading missing or not finite", ...), a pose skipped;
//   - coverage: poses accepted / total, and the fraction of all directions (a Fibonacci
//     sphere of kCoverageGridPoints) within coverage_angle_deg of an accepted pose's
//     measured up direction;
//   - at the end the two calibrations with their quality.
// In the text poses are numbered from 1; indices in the numbers are from 0.
//
// States:
//   waiting_for_pose  not at the target, or not still yet
//   holding           still within the tolerance of the target; hold_progress grows
//   pose_accepted     this sample completed a hold (the event holds its observation)
//   pose_refused      this sample refused a pose (the event says why)
//   computing         every pose is taken or skipped: the next feed() or finish() computes
//                     (retry() can still replace a pose before that)
//   done              both calibrations ran (status ok or fallback)
//   failed            a calibration was refused (the message says which and why)
// A non-finite sample never changes the state or the means: it is refused as an event.
#pragma once

#include <Eigen/Dense>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "model/calibration/calibrate.h"
#include "model/calibration/calibration_types.h"
#include "model/calibration/pose_set.h"
#include "model/calibration/stillness.h"

namespace physiod::calibration {

inline constexpr int kCoverageGridPoints = 1000;

struct GuidedOptions {
  PoseSet poses = icosahedron_pose_set();
  Reference reference;  // g, F and I: the magnetometer calibrations need field_uT > 0
  StillnessOptions stillness;  // hold_s (default 2 s) and the stillness tests
  double angle_tolerance_deg = 15.0;
  bool enforce_heading = false;
  double heading_tolerance_deg = 45.0;
  // A hold closer than this to an already accepted pose is refused (the icosahedron's
  // neighbours are 63.4 deg apart; a third of that leaves no doubt which pose it is).
  double duplicate_angle_deg = 20.0;
  double coverage_angle_deg = 40.0;
  Method accel_method = Method::magnitude9;
  std::optional<Method> mag_method;  // nullopt: auto
  CalibrateOptions calibrate;  // both sensors' (its raw_units: see the two below)
  // The raw units of each sensor's samples ("m/s^2", "uT" for the driver's SI samples),
  // stored in its calibration and enabling the acceptance's raw field check; empty: the
  // calibrate options' raw_units for both.
  std::string accel_raw_units, mag_raw_units;
};

enum class ProcedureState { waiting_for_pose, holding, pose_accepted, pose_refused, computing, done, failed };
enum class EventKind { none, pose_accepted, pose_refused, sample_refused, pose_skipped, pose_retried };

// The words of the states and events (as the watch's frames spell them), inline: the API's
// writers name them without linking the procedure.
constexpr std::string_view to_string(ProcedureState s) {
  switch (s) {
    case ProcedureState::waiting_for_pose: return "waiting_for_pose";
    case ProcedureState::holding: return "holding";
    case ProcedureState::pose_accepted: return "pose_accepted";
    case ProcedureState::pose_refused: return "pose_refused";
    case ProcedureState::computing: return "computing";
    case ProcedureState::done: return "done";
    case ProcedureState::failed: return "failed";
  }
  return "?";
}

constexpr std::string_view to_string(EventKind k) {
  switch (k) {
    case EventKind::none: return "none";
    case EventKind::pose_accepted: return "pose_accepted";
    case EventKind::pose_refused: return "pose_refused";
    case EventKind::sample_refused: return "sample_refused";
    case EventKind::pose_skipped: return "pose_skipped";
    case EventKind::pose_retried: return "pose_retried";
  }
  return "?";
}

struct ProcedureEvent {
  EventKind kind = EventKind::none;
  int sequence = 0;  // counts the events: a new event has a new number
  double t_s = 0.0;
  int pose = -1;
  std::string reason;       // refusals
  Observation observation;  // accepted: the mean raw vectors of the hold
  double angle_deg = 0.0;   // accepted: the hold's up direction to the target
};

struct Progress {
  ProcedureState state = ProcedureState::waiting_for_pose;
  int pose = -1;  // the target, -1 when none is left
  Eigen::Vector3d target_up = Eigen::Vector3d::UnitZ();
  std::optional<double> target_heading_deg;
  std::string target_text;              // describe_pose of the target
  double angle_to_go_deg = 180.0;       // the raw up direction now to the target's
  std::optional<double> heading_to_go_deg;  // target minus raw heading, (-180, 180] (advisory)
  double hold_progress = 0.0;
  bool still = false;
  ProcedureEvent last_event;
  int accepted = 0;
  int skipped = 0;
  int total = 0;
  double coverage = 0.0;  // fraction of directions within coverage_angle_deg of an accepted pose
  std::optional<CalibrationResult> accel;  // done / failed
  std::optional<CalibrationResult> mag;
  std::string message;  // failed: why
};

class GuidedProcedure {
 public:
  explicit GuidedProcedure(GuidedOptions options = {});
  Progress feed(const RawSample& s);
  // The current target is skipped; the next pose neither taken nor skipped is the target.
  Progress skip();
  // Pose i (taken, skipped or not yet) becomes the target again; its observation is dropped.
  Progress retry(int pose);
  // Computes with the poses taken so far (also before every pose is taken).
  Progress finish();
  const Progress& progress() const { return progress_; }
  // The accepted observations, in pose order (nullopt: not taken).
  const std::vector<std::optional<Observation>>& observations() const { return taken_; }

 private:
  void set_target(int pose);
  void advance();
  void event(EventKind kind, double t_s, int pose, std::string reason);
  void update_coverage();
  Progress compute();
  int nearest_taken(const Eigen::Vector3d& up, double& angle_deg) const;

  GuidedOptions options_;
  StillnessMonitor monitor_;
  std::vector<std::optional<Observation>> taken_;
  std::vector<bool> skipped_;
  std::vector<Eigen::Vector3d> coverage_grid_;
  bool hold_at_target_ = false;   // the current hold began at the target
  bool hold_refused_ = false;     // the current hold was refused already
  int just_accepted_ = -1;        // accepted, and the device has not moved since
  double last_t_s_ = 0.0;         // of the last sample (the time of skip and retry events)
  Progress progress_;
};

}  // namespace physiod::calibration
