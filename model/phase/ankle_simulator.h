// A simulated ankle IMU over a scripted stair session, with its ground truth: the test
// bench of the phase detector (METHOD.md section 3). Pure and deterministic: the same
// script, options and seed give the same samples.
//
// Kinematics. The foot alternates stance (the ankle joint fixed on a tread or the floor)
// and swing (the ankle joint moves to the next foothold). One stride = one stance + one
// swing of the instrumented foot = two steps of the walker, so on stairs a stride climbs
// two risers (2 x 17 cm = 34 cm, inside METHOD.md's measured 31-38 cm) and advances two
// treads (2 x 28 cm). A landing is a few level strides that turn the walker by 180 degrees
// (a switchback stairwell); level walking is strides of level_stride_m.
// The shank (which carries the sensor) has the attitude R = Rz(yaw) Ry(pitch) Rx(roll)
// (navigation frame x north, y west, z up; body frame x forward, y left, z up along the
// shank). During stance the shank rolls over the fixed foot: pitch ramps at a constant
// rate from stance_pitch_start_deg through stance_rotation_deg (tibial progression over
// the planted foot, about 30 degrees in walking: Perry and Burnfield 2010, Gait Analysis,
// ch. 4-5), with a small roll ramp (stance_roll_deg): the sensor on an ankle is NOT still
// during stance, unlike a foot-mounted one. In swing the shank swings back with a peak
// rate of swing_peak_rate_rads at mid-swing. The sensor sits at sensor_offset_m from the
// ankle joint in the shank frame, mounted with a fixed rotation (mount_*_deg).
// Every channel (ankle position, yaw, pitch, roll) is a quintic Hermite spline through
// knots with given values and rates and zero second derivative (stance start and end,
// mid-swing, heel strike): positions are C2, so the specific force is continuous; the
// swing of the ankle is then a minimum-jerk profile (Flash and Hogan 1985) bent through a
// mid-swing knot at the foot clearance.
//
// Sensors (body frame, exact from the analytic derivatives of the splines; the angular
// acceleration for the lever-arm term by a central difference of the analytic rate):
//   accel_mps2 = R_s^T (a_s + g z)   specific force, g = gravity_mps2, a_s the sensor's acceleration
//   gyro_rads  = omega_s              body angular rate of the sensor frame
//   field_uT   = R_s^T B (cos I, 0, -sin I)   the local field (field_uT, inclination_deg)
// each plus a constant bias and white Gaussian noise (per-sample sd). Random numbers:
// std::mt19937 with `seed`, uniform and normal made here (Box-Muller), so the samples are
// the same with every standard library.
//
// Ground truth: every stride's toe-off and heel-strike times, the ankle joint's height
// change and horizontal displacement, and its class; the phase segments (standing while
// the script stands, else the class of the running strides; a change of class between two
// strides is put in the middle of the stance between them).
#pragma once

#include <Eigen/Dense>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "model/phase/phase_types.h"

namespace physiod::phase {

enum class SegmentKind {
  stand,    // duration_s of standing still (upright shank)
  level,    // `strides` level strides
  ascend,   // `strides` strides up the stairs (one flight)
  descend,  // `strides` strides down
  turn,     // a landing: `strides` level strides turning by turn_deg in all
};

struct SessionSegment {
  SegmentKind kind = SegmentKind::stand;
  double duration_s = 0.0;  // stand only
  int strides = 0;          // the others
};

struct AnkleSimulatorOptions {
  double rate_hz = 200.0;            // sample rate, 40 to 1125 Hz (the ICM-20948's top rate)
  std::uint32_t seed = 20240611;     // std::mt19937 seed of the noise and the stride jitter
  // Stairs and gait.
  double stair_rise_m = 0.17;
  double stair_tread_m = 0.28;
  int steps_per_stride = 2;          // risers climbed per stride of one foot
  double level_stride_m = 1.30;      // horizontal length of a level stride
  double landing_stride_m = 0.60;    // horizontal length of a landing (turn) stride
  double turn_deg = 180.0;           // total heading change of one `turn` segment (+: left)
  double level_cycle_s = 1.10;       // stride durations (stance + swing)
  double ascent_cycle_s = 1.35;
  double descent_cycle_s = 1.20;
  double turn_cycle_s = 1.25;
  double stance_fraction = 0.60;     // stance / cycle
  double jitter = 0.05;              // each stride's durations scaled by 1 + U(-jitter, +jitter)
  double clearance_m = 0.06;         // ankle lift above the higher foothold at mid-swing
  // Shank rotation.
  double stance_pitch_start_deg = -10.0;  // shank pitch at heel strike (+: top of the shank forward)
  double stance_rotation_deg = 30.0;      // pitch change over the stance
  double stance_roll_deg = 4.0;           // roll change over the stance
  double swing_peak_rate_rads = 3.0;      // |pitch rate| at mid-swing (the shank swings back)
  // Sensor mounting: position in the shank frame (from the ankle joint) and rotation.
  Eigen::Vector3d sensor_offset_m{0.0, 0.04, 0.08};
  double mount_roll_deg = 5.0, mount_pitch_deg = -8.0, mount_yaw_deg = 10.0;
  // Environment.
  double gravity_mps2 = 9.80665;
  double field_uT = 50.0;
  double inclination_deg = 65.0;
  // Sensor errors: white noise sd per sample, constant biases.
  double accel_noise_mps2 = 0.03;
  double gyro_noise_rads = 0.005;
  double field_noise_uT = 0.3;
  Eigen::Vector3d accel_bias_mps2{0.05, -0.03, 0.04};
  Eigen::Vector3d gyro_bias_rads{0.004, -0.003, 0.005};
  Eigen::Vector3d field_bias_uT{1.0, -0.5, 0.8};
};

// Empty when the options are usable, else the first problem found.
std::string validate(const AnkleSimulatorOptions& o);

struct TrueStride {
  double t_start_s = 0.0;   // toe-off
  double t_end_s = 0.0;     // heel strike
  double dz_m = 0.0;        // ankle joint height change
  double length_m = 0.0;    // ankle joint horizontal displacement
  StrideClass stride_class = StrideClass::level;
};

struct TruePhase {
  double t_start_s = 0.0;
  double t_end_s = 0.0;
  ExercisePhase phase = ExercisePhase::rest;
};

struct SimulatedSession {
  bool ok = false;
  std::string message;               // why not, when !ok
  std::vector<ImuSample> samples;    // t_s = k / rate_hz from 0
  std::vector<TrueStride> strides;
  std::vector<TruePhase> phases;     // contiguous, from 0 to the end
  double duration_s = 0.0;
};

// The script is played from t = 0, the athlete standing upright; a stand of 1 s is added
// at the end when the script does not end standing. Refused (ok false): bad options, an
// empty script, a stand with a non-positive duration, a walking segment with no strides.
SimulatedSession simulate_ankle_session(const std::vector<SessionSegment>& script,
                                        const AnkleSimulatorOptions& options);

// The same ankle generated as it goes, for a closed-loop simulator that decides each
// segment from what happened so far: segments are appended one at a time and samples taken
// in order. The kinematics are those of simulate_ankle_session on the concatenated script
// (the same knots: a stride appended after a stride continues its gait, with no pause),
// but the random numbers differ: the stride jitter draws from `seed` and the sensor noise
// from `seed + 1` (two mt19937 streams, since here the two interleave). No ground truth is
// kept (the caller knows what it appended) and memory stays bounded however long it runs.
// The athlete starts standing upright, as in simulate_ankle_session.
class AnkleStream {
 public:
  // The options must pass validate().
  explicit AnkleStream(const AnkleSimulatorOptions& options);
  AnkleStream(AnkleStream&&) noexcept;
  AnkleStream& operator=(AnkleStream&&) noexcept;
  ~AnkleStream();

  // Appends one segment; false (nothing appended) when a stand's duration is not positive
  // or a walking segment has no strides.
  bool append(const SessionSegment& segment);
  // The end of the appended motion, s: every sample before it is final.
  double planned_until_s() const;
  // The next sample (t_s = k / rate_hz, k counting from 0) when it lies before
  // planned_until_s(); otherwise false and nothing is taken.
  bool next(ImuSample& out);
  // Skips the samples before t_s (and forgets the motion they needed): for a caller that
  // stopped taking samples, so that memory stays bounded.
  void skip_to(double t_s);

 private:
  struct State;
  std::unique_ptr<State> state_;
};

// A canned stair session: stand 5 s, 10 level strides, then `flights` flights of
// `strides_per_flight` strides up (each but the last followed by a 2-stride landing turn),
// stand 4 s, the same flights down, 10 level strides, stand 5 s.
std::vector<SessionSegment> stair_session_script(int flights, int strides_per_flight);

}  // namespace physiod::phase
