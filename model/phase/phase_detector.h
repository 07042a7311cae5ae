// The exercise phase (ascending, descending, level, standing) from an ankle IMU, live: an
// explicit state machine fed one sample at a time (METHOD.md section 3).
//
// Method.
//  1. Stance (zero-velocity) detection. A sample passes when |gyro| < gyro_threshold_rads
//     and | |accel| - g | < accel_tolerance_mps2: the gyroscope-norm and accelerometer-
//     magnitude tests that the SHOE detector combines into one statistic (Skog, Handel,
//     Nilsson and Rantakokko 2010, "Zero-velocity detection: an algorithm evaluation",
//     IEEE TBME 57(11), eqs. 10-15, and their angular-rate energy detector, eq. 17). The
//     detector's sample flag is "all of the last window_s passed". This test only segments
//     the strides (stance / swing); the zero-velocity update itself is at the stillest
//     sample of the stance (4.), so the thresholds are loose. On the ankle the shank rolls
//     over the planted foot at about 1 rad/s during stance, so the gyro threshold is looser
//     than a foot-mounted one (Skog et al. tune 0.1-0.5 rad/s equivalents; METHOD.md
//     section 3), and a still period must last min_stance_s (counted with the window) to
//     be a stance: the swing passes through zero angular rate twice, for a few ms, and the
//     accelerometer test and the duration refuse those. gyro 1.1 rad/s: the simulated ankle
//     turns at ~0.7-0.9 rad/s in stance. accel 2.0 m/s^2 (was 1.0; the real data moved it):
//     on stair descent the foot lands on the forefoot and its flat phase is short, and at
//     40 Hz an anti-alias filter (the chip's or a decimator's) spreads the heel-strike
//     impact (10-16 g on the gaitmap feet) over the neighbouring samples; with 1.0 the
//     gaitmap right foot decimated to 40 Hz lost 10 of its 19 stances down the stairs.
//  1b. On a shank (mount shank, or automatic once the mount is found to be a shank: the
//     strides' least stance rates, or kSwingsForShank swings with no still stance) the
//     stance is found from the gait events of the rate about the leg's main axis instead
//     (gait_events.h: initial contact starts it, final contact ends it; Aminian et al.
//     2002, Salarian et al. 2004), because a shank is never still (issue 16: 0.2-1.2
//     rad/s at its stillest on real recordings); the anchor (4.) is its least-moving
//     sample by the same statistic. The axis and up come from leg_axis.h (the sensor may
//     be strapped any way round the leg, upside down included).
//  2. Stride segmentation, stance to stance: a swing is the time between two stances. A
//     swing shorter than min_swing_s is bridged (the stance goes on: a shuffle, or noise);
//     one longer than max_swing_s, a gap in the timestamps over max_gap_s during it, a
//     stance-to-stance time under min_stride_s, or a gyroscope reading at its rail
//     (kSaturationShare of gyro_full_scale_rads) since the stride's first anchor, gives no
//     stride (counted as discarded; saturation also counted on its own).
//  3. Strapdown integration, continuous from the first stance on (Titterton and Weston
//     2004, Strapdown Inertial Navigation Technology, ch. 3 and 11): attitude quaternion q
//     (body to navigation, z up) advanced by the rotation vector of two samples with its
//     coning term (see rotate_body in the .cpp); specific force rotated to the navigation
//     frame, gravity (0, 0, g) removed, velocity and position by the trapezoid rule.
//  4. Zero-velocity update at the stillest sample of each stance (Foxlin 2005, "Pedestrian
//     tracking with shoe-mounted inertial sensors", IEEE CG&A 25(6); issue 16): the sample
//     of least window-mean statistic (|gyro| / gyro_threshold)^2 + ((|a| - g) /
//     accel_tolerance)^2 within the first zupt_search_s of the stance (0.3 s: the foot is
//     flat from ~10 % to ~30-40 % of a ~1.1 s gait cycle, Perry and Burnfield 2010, ch. 4,
//     so the stillest moment falls in that span after the stance test passes; a longer
//     stance gets a new anchor every zupt_search_s). The velocity there is the integration
//     error; taken to have grown linearly since the last anchor, its integral v T / 2
//     comes off the position (the linear de-drifting of x-io's Gait-Tracking). The first
//     still sample, used before, lies at the end of heel strike, when the foot is still
//     coming down: the level strides came out 3-14 cm high. At the same anchor the roll
//     and pitch are reset from the window-mean specific force (gravity alone there); yaw is
//     free (it does not enter the height). The first stance aligns roll and pitch in full.
//  5. The stride: dz_m = the corrected vertical displacement of the swing, length_m its
//     horizontal length. Class: ascent when dz_m > class_threshold_m, descent when
//     dz_m < -class_threshold_m, else level (METHOD.md: stair strides rise 31-38 cm, level
//     strides stay within +-5.5 cm; the default 0.15 m is halfway).
//  6. The phase, with hysteresis: a change to the phase of a stride class needs
//     strides_to_change consecutive strides of that class; the new phase is dated from the
//     start of the first of them. Standing: no stride for standing_after_s (dated from the
//     end of the last stride). The detector starts standing (a session starts at rest).
//     Confidence: the share of the last confidence_strides strides whose class agrees with
//     the phase (1 for standing).
//
// States (DetectorState):
//   initialising  no attitude yet: waiting for a first stance (also after a gap in time)
//   stance        foot planted: the stillest sample is looked for, then anchored (4.)
//   swing         a stance candidate is watched (strapdown integration in both states)
//
// Units: t_s seconds (the stream's own clock); accel m/s^2 (specific force, gravity
// included); gyro rad/s; positions m in the navigation frame (z up). The magnetometer is
// not used (yaw does not enter the height change).
//
// Pure: Eigen and the standard library only; no I/O, no clock, no threads.
#pragma once

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <deque>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "model/phase/gait_events.h"
#include "model/phase/leg_axis.h"
#include "model/phase/phase_types.h"

namespace physiod::phase {

// The lowest sample rate the detector accepts (validate() says why).
inline constexpr double kMinRateHz = 40.0;
// A clipped reading sits at 32767 / 32768 of the full scale; 0.99 leaves room for a bias
// correction applied before the detector.
inline constexpr double kSaturationShare = 0.99;

struct PhaseDetectorOptions {
  double rate_hz = 200.0;                // nominal sample rate (>= kMinRateHz): converts window_s to samples
  double gravity_mps2 = 9.80665;
  // Stance test.
  double window_s = 0.05;                // every sample of this window must pass
  double gyro_threshold_rads = 1.1;      // |gyro| below this (ankle: the shank rotates in stance)
  double accel_tolerance_mps2 = 2.0;     // | |accel| - g | below this (see 1.)
  double min_stance_s = 0.10;            // a stance lasts at least this (window included)
  double zupt_search_s = 0.30;           // the stillest stance sample is looked for this long (see 4.)
  // Stride segmentation.
  double min_swing_s = 0.15;             // shorter swings are bridged
  double max_swing_s = 2.5;              // longer swings give no stride
  double min_stride_s = 0.40;            // stance start to stance start
  double max_gap_s = 0.10;               // a larger time step ends a swing without a stride
  // The gyroscope's full scale: a stride with a sample at kSaturationShare of it on any axis
  // is discarded (its integration has lost the clipped part of the rotation). Default: the
  // ICM-20948's widest range, +-2000 dps (datasheet table 1, FS_SEL = 3); set the range
  // the chip is configured for.
  double gyro_full_scale_rads = 2000.0 * 3.14159265358979323846 / 180.0;
  // Classes and phase.
  double class_threshold_m = 0.15;       // |dz| above: ascent / descent
  double standing_after_s = 2.0;         // no stride for this long: standing
  int strides_to_change = 2;             // hysteresis: agreeing strides needed for a change
  int confidence_strides = 4;            // strides in the confidence figure
  // Where the sensor is: foot (stance by stillness), shank (stance from the gait events of
  // the sagittal rate, gait_events.h), or automatic: stillness until the strides show a
  // shank (leg_axis.h, classify_mount), then the events.
  Mount mount = Mount::automatic;
};

// Empty when the options are usable, else the first problem found.
std::string validate(const PhaseDetectorOptions& o);

enum class DetectorState { initialising, stance, swing };
std::string_view to_string(DetectorState s);

struct StrideEvent {
  double t_start_s = 0.0;   // end of the stance before (toe-off)
  double t_end_s = 0.0;     // start of the stance after (the first sample of its window)
  double dz_m = 0.0;        // height change, + up
  double length_m = 0.0;    // horizontal displacement
  StrideClass stride_class = StrideClass::level;
  double margin_m = 0.0;    // distance of dz_m from the nearest class boundary
  double stance_rate_rads = 0.0;  // the least window-mean |gyro| in the stance that ends it
};

struct PhaseChange {
  double t_s = 0.0;         // the time of the sample that decided it
  double t_start_s = 0.0;   // when the new phase began (see 6. above)
  ExercisePhase from = ExercisePhase::rest;
  ExercisePhase to = ExercisePhase::rest;
  double confidence = 0.0;  // 0..1
};

enum class FeedStatus {
  used,
  refused,  // a non-finite value, or a time not after the previous sample's
};
std::string_view to_string(FeedStatus s);

struct FeedResult {
  FeedStatus status = FeedStatus::used;
  std::optional<StrideEvent> stride;
  std::optional<PhaseChange> change;
};

struct DetectorCounters {
  long samples_fed = 0;
  long samples_refused = 0;
  long gaps = 0;               // time steps over max_gap_s
  long stances = 0;
  long swings_bridged = 0;
  long strides = 0;
  long strides_discarded = 0;  // too long, too short, cut by a gap, or saturated
  long gyro_saturated_samples = 0;
  long strides_saturated = 0;  // discarded because the gyroscope saturated in them
  long phase_changes = 0;
};

struct PhaseDetectorCreated;

class PhaseDetector {
 public:
  static PhaseDetectorCreated create(const PhaseDetectorOptions& options);

  FeedResult feed(const ImuSample& sample);

  DetectorState state() const { return state_; }
  ExercisePhase phase() const { return phase_; }
  double phase_confidence() const;
  const DetectorCounters& counters() const { return counters_; }
  const PhaseDetectorOptions& options() const { return options_; }
  // Body to navigation attitude (valid once out of initialising).
  const Eigen::Quaterniond& attitude() const { return q_; }
  // The leg's main rotation axis and up at rest, in the sensor frame (leg_axis.h).
  LegAxis leg_axis() const { return axis_search_.result(); }
  // The mount given in the options, else the one found.
  Mount mount() const;
  // From the strides so far: foot or shank from the last kMountStrides strides' least
  // stance rates, shank when kSwingsForShank swings found no still stance, automatic
  // (undecided: the stillness test segments) before either. With a mount given, the
  // strides are segmented its way, so this is not an independent check of it: run an
  // automatic detector beside it for that (physio phase does).
  Mount found_mount() const;
  static constexpr int kMountStrides = 8;

 private:
  explicit PhaseDetector(const PhaseDetectorOptions& options);
  bool passes(const ImuSample& s) const;
  double stillness(const ImuSample& s) const;
  void start_search(double t_s);
  void integrate(const ImuSample& s, double dt_s);
  void end_swing();
  void consider_best(const ImuSample& s);
  void foot_step(const ImuSample& s, bool still, FeedResult& r);
  bool refresh_axis();
  void shank_step(const ImuSample& s, const GaitEventsOut& ev, FeedResult& r);
  // Mid-swing peaks with no stride from the stillness test in between that make the mount
  // a shank (automatic mount): four strides of the leg, ~4-5 s of walking.
  static constexpr int kSwingsForShank = 4;
  static constexpr double kAxisRefreshS = 0.5;
  std::optional<StrideEvent> anchor(double t_now_s);
  std::optional<PhaseChange> classify(const StrideEvent& e, double t_s);
  std::optional<PhaseChange> change_to(ExercisePhase p, double t_s, double t_start_s);

  PhaseDetectorOptions options_;
  LegAxisSearch axis_search_;
  GaitEventDetector events_;
  std::optional<Eigen::Vector3d> axis_;  // the main rotation axis the events use
  double axis_refreshed_s_ = 0.0;
  bool searching_ = false;               // shank: the anchor of this stance is still sought
  int swings_without_stance_ = 0;        // mid-swing peaks since the last stillness stride
  std::deque<double> stance_rates_;  // of the last kMountStrides strides
  int window_n_ = 1;            // samples in the stance window
  int confirm_n_ = 1;           // consecutive flagged samples that confirm a stance
  DetectorState state_ = DetectorState::initialising;
  DetectorCounters counters_;

  // The stance window: pass flags, times and stillness statistics of the last window_n_ samples.
  std::deque<bool> passes_;
  std::deque<double> times_;
  std::deque<double> stillness_;
  std::deque<Eigen::Vector3d> accel_window_;
  std::deque<double> rates_;     // |gyro| over the window, and their sum
  double rate_sum_ = 0.0;
  Eigen::Vector3d accel_window_sum_ = Eigen::Vector3d::Zero();
  int passing_ = 0;
  double stillness_sum_ = 0.0;
  int flagged_run_ = 0;         // consecutive samples whose window passed
  Eigen::Vector3d accel_run_sum_ = Eigen::Vector3d::Zero();  // over the flagged run (initial alignment)

  bool have_previous_ = false;
  ImuSample previous_;
  Eigen::Quaterniond q_ = Eigen::Quaterniond::Identity();
  Eigen::Vector3d f_nav_prev_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_ = Eigen::Vector3d::Zero(), p_ = Eigen::Vector3d::Zero();
  // The last zero-velocity anchor: its de-drifted position and time.
  Eigen::Vector3d p_anchor_ = Eigen::Vector3d::Zero();
  double t_anchor_s_ = 0.0;
  // The search for the stillest sample of the current stance: its statistic and state.
  double search_start_s_ = 0.0;
  double best_stat_ = 0.0;
  double best_t_s_ = 0.0;
  Eigen::Vector3d best_p_ = Eigen::Vector3d::Zero(), best_v_ = Eigen::Vector3d::Zero();
  Eigen::Quaterniond best_q_ = Eigen::Quaterniond::Identity();
  // The tilt error's accumulators since the last anchor (see anchor()), and their values at
  // the stillest sample.
  double weight_ = 0.0, best_weight_ = 0.0;
  Eigen::Vector3d s1_ = Eigen::Vector3d::Zero(), s2_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d best_s1_ = Eigen::Vector3d::Zero(), best_s2_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d best_f_body_ = Eigen::Vector3d::Zero();  // window-mean specific force there
  double least_rate_rads_ = 0.0;  // the least window-mean |gyro| of the stance so far
  double stance_start_s_ = 0.0;
  double swing_start_s_ = 0.0;
  double candidate_t_s_ = 0.0;  // the first sample of the window of the latest still run
  // The stride whose swing has ended, waiting for its stance's anchor.
  struct Pending {
    double t_start_s = 0.0;
    double t_end_s = 0.0;
    bool discard = false;      // too long a swing or too short a stride
  };
  std::optional<Pending> pending_;
  std::optional<double> last_saturated_t_s_;  // the last sample with a clipped rate
  // The anchor the next stride's integration starts from (the last one that closed a
  // stride; anchors within a stance do not start a new stride's record).
  double stride_from_s_ = -std::numeric_limits<double>::infinity();

  ExercisePhase phase_ = ExercisePhase::rest;
  std::optional<double> last_stride_end_s_;
  std::deque<StrideClass> recent_;
  StrideClass run_class_ = StrideClass::level;
  int run_length_ = 0;
  double run_start_s_ = 0.0;
};

struct PhaseDetectorCreated {
  std::optional<PhaseDetector> detector;  // empty when the options are refused
  std::string message;
};

// A whole record through the detector: every stride, every change, and the phase
// segments from the first to the last sample (contiguous; a change dated earlier than the
// segment it ends clips it).
struct PhaseSegment {
  double t_start_s = 0.0;
  double t_end_s = 0.0;
  ExercisePhase phase = ExercisePhase::rest;
};

struct PhaseTrack {
  bool ok = false;
  std::string message;
  std::vector<StrideEvent> strides;
  std::vector<PhaseChange> changes;
  std::vector<PhaseSegment> segments;
  DetectorCounters counters;
  LegAxis leg;                      // at the end of the record
  Mount mount = Mount::automatic;   // PhaseDetector::found_mount() at the end of the record
};

PhaseTrack detect_phases(const std::vector<ImuSample>& samples, const PhaseDetectorOptions& options);

}  // namespace physiod::phase
