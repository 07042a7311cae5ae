// Still moments in a raw IMU stream, for the static calibrations (METHOD.md section 1: each
// observation is the mean of the raw vectors over a still pose): a streaming monitor for
// the guided procedure, and a batch search for `physio calibrate` on a recorded tumble.
//
// A window (the last window_s seconds) is still when
//   - accelerometer dispersion: the SD of each axis over the window (population SD),
//     divided by the magnitude of the window's mean vector, is at most
//     max_accel_dispersion (default 2 %). Why 2 %: MEMS accelerometer noise at ~100 Hz is
//     0.1-0.3 % of g RMS per axis and a hand-held device adds tremor of up to ~1 % g
//     (zero-mean: it does not bias the mean); a steady turn by theta radians across the
//     window gives a per-axis SD of about theta / sqrt(12) of g, so 2 % refuses turns of
//     more than ~4 deg per window, far below the pose tolerance, while any real move
//     between poses (tens of degrees per second) reads 10 % or more;
//   - magnetometer dispersion, the same figure for the raw field, at most
//     max_mag_dispersion (default 3 %; 0 disables it): it catches a turn about the vertical,
//     which the accelerometer cannot see (at I = 60 deg the horizontal field is half the
//     total, so 3 % is a heading change of ~12 deg per window), above magnetometer noise
//     (~1 % of the field for small MEMS magnetometers);
//   - gyroscope, when every sample of the window has one: the RMS of |gyro| over the window
//     is at most max_gyro_rms_rps (default 0.1 rad/s = 5.7 deg/s): an uncalibrated MEMS gyro
//     reads zero-rate offsets of up to ~0.05 rad/s (+-3 deg/s datasheet ranges) and hand
//     tremor ~0.02 rad/s, which must pass; turning 0.1 rad/s for a 2-s hold moves 11 deg.
// Units: the raw vectors in whatever unit the sensor gives (the dispersions are ratios),
// gyro rad/s, t_s seconds.
//
// The hold: from the first sample of the first still window, as long as every window is
// still; held_s = t - t_start, hold_progress = min(1, held_s / hold_s) (so it jumps to
// window_s / hold_s when the first window passes: those samples were still too). The hold's
// means are over all its samples. A gap in time over max_gap_s or time going backwards
// restarts the monitor (nothing can be said across a gap). A sample with a non-finite value
// (accelerometer, magnetometer, or the gyroscope when has_gyro) is not used: it leaves the
// window, the hold and the means as they were.
#pragma once

#include <Eigen/Dense>
#include <deque>
#include <span>
#include <vector>

#include "model/calibration/calibration_types.h"

namespace physiod::calibration {

struct RawSample {
  double t_s = 0.0;
  Eigen::Vector3d accel = Eigen::Vector3d::Zero();
  Eigen::Vector3d mag = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();  // rad/s
  bool has_gyro = false;
};

// True when accel and mag (and gyro when has_gyro) and t_s are finite.
bool is_finite(const RawSample& s);

struct StillnessOptions {
  double window_s = 1.0;
  double hold_s = 2.0;
  double max_accel_dispersion = 0.02;
  double max_mag_dispersion = 0.03;  // 0: not checked
  double max_gyro_rms_rps = 0.1;
  double max_gap_s = 0.25;
  // find_still_moments: consecutive still segments whose mean up directions are closer than
  // this are one pose interrupted by a jolt, and are merged (sample-weighted means).
  double merge_angle_deg = 5.0;
};

struct StillnessReport {
  bool sample_used = false;  // false: a non-finite sample, ignored
  bool window_full = false;  // window_s of samples since the last restart
  bool still = false;        // the window is full and passes every test
  double accel_dispersion = 0.0;  // of the window (see above)
  double mag_dispersion = 0.0;
  double gyro_rms_rps = 0.0;      // 0 without a gyroscope
  double held_s = 0.0;            // 0 when not still
  double hold_progress = 0.0;     // 0..1
  int hold_samples = 0;
  // Means over the hold while still, else over the window (what the device reads now).
  Eigen::Vector3d mean_accel = Eigen::Vector3d::Zero();
  Eigen::Vector3d mean_mag = Eigen::Vector3d::Zero();
  Eigen::Vector3d mean_gyro = Eigen::Vector3d::Zero();
};

class StillnessMonitor {
 public:
  explicit StillnessMonitor(const StillnessOptions& options = {});
  StillnessReport feed(const RawSample& s);
  void restart();  // forget the window and the hold
  const StillnessReport& last() const { return last_; }
  // The means of the current hold as an observation (zeros when not holding).
  Observation hold_observation() const;
  double hold_start_s() const { return hold_start_s_; }

 private:
  StillnessOptions options_;
  std::deque<RawSample> window_;
  double first_t_s_ = 0.0;  // the first sample since the last restart
  bool holding_ = false;
  double hold_start_s_ = 0.0;
  int hold_n_ = 0;
  Eigen::Vector3d sum_accel_ = Eigen::Vector3d::Zero(), sum_mag_ = Eigen::Vector3d::Zero(),
                  sum_gyro_ = Eigen::Vector3d::Zero();
  StillnessReport last_;
};

// One still segment of a stream: its time span, its sample count, how many maximal still
// holds it merges, and the mean raw vectors.
struct StillSegment {
  double t_start_s = 0.0;
  double t_end_s = 0.0;
  int samples = 0;
  int merged = 1;
  Observation observation;
};

// The maximal still holds of at least hold_s (as StillnessMonitor finds them), in time
// order; a hold whose mean up direction (accelerometer) is within merge_angle_deg of the
// previous segment's is merged into it. Non-finite samples are skipped (as the monitor
// does); a gap over max_gap_s ends a hold.
std::vector<StillSegment> find_still_segments(std::span<const RawSample> samples, const StillnessOptions& options = {});
// Their observations, for the calibrations.
std::vector<Observation> find_still_moments(std::span<const RawSample> samples, const StillnessOptions& options = {});

}  // namespace physiod::calibration
