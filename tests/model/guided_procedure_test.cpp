// The still-moment detector (model/calibration/stillness.h) and the guided 12-pose
// calibration (guided_procedure.h) on simulated raw streams: a device with accelerometer
// scale/offset errors and magnetometer hard and soft iron, 100 Hz, 0.5 % noise and a small
// hand tremor, moved (slerp) from pose to pose and held at each for 3 s. Checked: all 12
// poses accepted and a calibration whose normalised magnitudes spread by less than 1 % SD
// (and that recovers the true error model), a pose refused when the device moves during its
// hold and then accepted, a pose taken twice refused, a stream that never reaches its pose
// staying in waiting_for_pose with the angle to go shrinking, non-finite samples refused
// without touching the means, skip and retry. Random numbers: tests/support/rng.h, seeds
// stated at each use.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "model/calibration/guided_procedure.h"
#include "model/calibration/pose_set.h"
#include "model/calibration/stillness.h"
#include "tests/support/rng.h"

namespace physiod::calibration {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kG = 9.80665;
constexpr double kFieldUt = 50.0;
constexpr double kInclination = 60.0 * kDeg;
constexpr double kRateHz = 100.0;

// The true sensor: raw = D v + b per sensor (v the true specific force in m/s^2 or field in
// uT, in the sensor frame), gyro = omega + bias. D symmetric, so the 9-parameter
// calibrations can recover G = D^-1 and o = -D^-1 b exactly.
struct TrueSensor {
  Eigen::Matrix3d accel_d, mag_d;
  Eigen::Vector3d accel_b, mag_b, gyro_bias_rps;
};

TrueSensor true_sensor() {
  TrueSensor t;
  t.accel_d << 1.03, 0.01, -0.005, 0.01, 0.98, 0.008, -0.005, 0.008, 1.01;
  t.accel_b = Eigen::Vector3d(0.20, -0.15, 0.25);  // m/s^2 (~0.02 g)
  t.mag_d << 1.10, 0.05, -0.03, 0.05, 0.92, 0.04, -0.03, 0.04, 1.05;  // soft iron + scale
  t.mag_b = Eigen::Vector3d(15.0, -10.0, 25.0);                      // hard iron, uT
  t.gyro_bias_rps = Eigen::Vector3d(0.01, -0.02, 0.015);
  return t;
}

Reference reference() { return Reference{kG, kFieldUt, kInclination}; }

// The stream: a continuous raw sample sequence at kRateHz. Moves are slerps with a
// smoothstep time law (zero rate at both ends); holds carry a hand tremor: a rotation wobble
// of kTremorRad at 9 Hz about each axis (random phases) and a linear acceleration of
// kTremorMps2 at 9 Hz; noise N(0, (0.5 % of g or F)^2) per axis on the true vectors.
constexpr double kNoiseFraction = 0.005;
constexpr double kTremorRad = 0.0004;  // 0.02 deg: a rate of ~0.02 rad/s
constexpr double kTremorMps2 = 0.03;

class StreamWriter {
 public:
  StreamWriter(const TrueSensor& sensor, std::uint32_t seed, const Eigen::Matrix3d& start)
      : sensor_(sensor), rng_(seed), r_(start) {
    for (double& p : phase_) p = 2.0 * std::numbers::pi * rng_.uniform();
  }
  void move_to(const Eigen::Matrix3d& target, double duration_s) {
    const Eigen::Quaterniond q0(r_), q1(target);
    const int n = std::max(1, static_cast<int>(std::lround(duration_s * kRateHz)));
    for (int i = 1; i <= n; ++i) {
      const double x = static_cast<double>(i) / n, tau = x * x * (3.0 - 2.0 * x);
      const Eigen::Matrix3d next = q0.slerp(tau, q1).toRotationMatrix();
      emit(next, false);
    }
  }
  void hold(double duration_s) {
    const int n = static_cast<int>(std::lround(duration_s * kRateHz));
    for (int i = 0; i < n; ++i) emit(r_, true);
  }
  std::vector<RawSample>& samples() { return samples_; }
  const Eigen::Matrix3d& rotation() const { return r_; }

 private:
  // One sample at rotation `next` (sensor to level); the rate is the rotation from the last
  // sample's pose to this one over one sample period, in the sensor frame.
  void emit(const Eigen::Matrix3d& next, bool tremor) {
    const double dt = 1.0 / kRateHz;
    t_s_ += dt;
    Eigen::Vector3d wobble = Eigen::Vector3d::Zero(), wobble_rate = Eigen::Vector3d::Zero(),
                    linear = Eigen::Vector3d::Zero();
    if (tremor) {
      const double w = 2.0 * std::numbers::pi * 9.0;
      for (int k = 0; k < 3; ++k) {
        wobble(k) = kTremorRad * std::sin(w * t_s_ + phase_[k]);
        wobble_rate(k) = kTremorRad * w * std::cos(w * t_s_ + phase_[k]);
        linear(k) = kTremorMps2 * std::sin(w * t_s_ + phase_[k + 3]);
      }
    }
    const Eigen::AngleAxisd step(r_.transpose() * next);
    const Eigen::Vector3d omega = step.angle() / dt * step.axis() + wobble_rate;
    r_ = next;
    const Eigen::Matrix3d r =
        wobble.norm() > 0.0 ? Eigen::Matrix3d(r_ * Eigen::AngleAxisd(wobble.norm(), wobble.normalized())) : r_;
    const Eigen::Vector3d accel = r.transpose() * Eigen::Vector3d(0.0, 0.0, kG) + linear;
    const Eigen::Vector3d field = r.transpose() * (kFieldUt * Eigen::Vector3d(0.0, std::cos(kInclination), -std::sin(kInclination)));
    RawSample s;
    s.t_s = t_s_;
    s.accel = sensor_.accel_d * (accel + kNoiseFraction * kG * noise3()) + sensor_.accel_b;
    s.mag = sensor_.mag_d * (field + kNoiseFraction * kFieldUt * noise3()) + sensor_.mag_b;
    s.gyro = omega + sensor_.gyro_bias_rps + 0.005 * noise3();
    s.has_gyro = true;
    samples_.push_back(s);
  }
  Eigen::Vector3d noise3() { return Eigen::Vector3d(rng_.normal(), rng_.normal(), rng_.normal()); }

  TrueSensor sensor_;
  test::Rng rng_;
  Eigen::Matrix3d r_;
  double t_s_ = 0.0;
  double phase_[6] = {};
  std::vector<RawSample> samples_;
};

// The pose an operator takes for a target: its up direction and heading, off by a random
// tilt of up to 5 deg (a hand-held pose) and a heading error of up to +-20 deg (the raw
// magnetometer's advisory heading).
Eigen::Matrix3d operator_pose(const Pose& p, test::Rng& rng) {
  const double heading = (*p.heading_deg + 40.0 * (rng.uniform() - 0.5)) * kDeg;
  const Eigen::Vector3d axis = Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal()).normalized();
  return sensor_to_level(p.up, heading) * Eigen::AngleAxisd(5.0 * kDeg * rng.uniform(), axis).toRotationMatrix();
}

// A start pose well away from every target.
Eigen::Matrix3d start_pose() { return sensor_to_level(Eigen::Vector3d(0.3, -0.4, 0.87).normalized(), 1.0); }

struct StreamRun {
  Progress last;
  std::vector<ProcedureEvent> events;
  std::vector<Progress> progress;  // every report
};

StreamRun feed_all(GuidedProcedure& gp, const std::vector<RawSample>& samples) {
  StreamRun run;
  int seq = gp.progress().last_event.sequence;
  for (const RawSample& s : samples) {
    run.last = gp.feed(s);
    run.progress.push_back(run.last);
    if (run.last.last_event.sequence != seq) {
      seq = run.last.last_event.sequence;
      run.events.push_back(run.last.last_event);
    }
  }
  return run;
}

int count_events(const StreamRun& run, EventKind kind) {
  return static_cast<int>(std::count_if(run.events.begin(), run.events.end(), [&](const ProcedureEvent& e) { return e.kind == kind; }));
}

// Normalised magnitudes |G raw + o| / ref over the observations: their SD.
double normalised_sd(const Calibration& c, const std::vector<Eigen::Vector3d>& raw, double ref) {
  double s = 0.0, s2 = 0.0;
  for (const Eigen::Vector3d& v : raw) {
    const double h = c.apply(v).norm() / ref;
    s += h;
    s2 += h * h;
  }
  const double n = static_cast<double>(raw.size()), mean = s / n;
  return std::sqrt(std::max(0.0, s2 / n - mean * mean));
}

// ---------------------------------------------------------------------------------------
// Stillness.

TEST(Stillness, HoldOfAStillDeviceAndItsMeans) {
  // Seed 21: a still device (noise and tremor only) for 3 s.
  StreamWriter w(true_sensor(), 21, start_pose());
  w.hold(3.0);
  StillnessMonitor m;
  StillnessReport r;
  double first_still_s = -1.0, full_s = -1.0;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const RawSample& s : w.samples()) {
    r = m.feed(s);
    sum += s.accel;
    if (r.still && first_still_s < 0.0) first_still_s = s.t_s;
    if (r.hold_progress >= 1.0 && full_s < 0.0) full_s = s.t_s;
  }
  // The first window is full after 1 s (t = 0.01 .. 1.01 s), the hold after 2 s.
  EXPECT_NEAR(first_still_s, 1.01, 1e-9);
  EXPECT_NEAR(full_s, 2.01, 1e-9);
  EXPECT_TRUE(r.still);
  EXPECT_EQ(r.hold_samples, 300);
  EXPECT_LT((r.mean_accel - sum / 300.0).norm(), 1e-12);
  EXPECT_LT((m.hold_observation().accel - sum / 300.0).norm(), 1e-12);
  std::printf("[ measured ] still device: accel dispersion %.4f, mag dispersion %.4f, gyro rms %.4f rad/s\n",
              r.accel_dispersion, r.mag_dispersion, r.gyro_rms_rps);
  EXPECT_LT(r.accel_dispersion, 0.01);
}

TEST(Stillness, MotionTurnsAboutTheVerticalGapsAndNaN) {
  const TrueSensor sensor = true_sensor();
  // A move of 60 deg in 2 s: never still while moving.
  {
    StreamWriter w(sensor, 22, start_pose());
    w.move_to(start_pose() * Eigen::AngleAxisd(60.0 * kDeg, Eigen::Vector3d::UnitX()).toRotationMatrix(), 2.0);
    StillnessMonitor m;
    int still = 0;
    double max_dispersion = 0.0;
    for (const RawSample& s : w.samples()) {
      const StillnessReport r = m.feed(s);
      still += r.still;
      if (r.window_full) max_dispersion = std::max(max_dispersion, r.accel_dispersion);
    }
    EXPECT_EQ(still, 0);
    std::printf("[ measured ] 60 deg in 2 s: accel dispersion up to %.3f\n", max_dispersion);
  }
  // A turn about the vertical (40 deg in 2 s): the accelerometer cannot see it, the gyro
  // and the magnetometer do (each alone).
  for (const bool with_gyro : {true, false}) {
    StreamWriter w(sensor, 23, start_pose());
    w.move_to(Eigen::AngleAxisd(40.0 * kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix() * start_pose(), 2.0);
    StillnessOptions o;
    StillnessMonitor m(o);
    int still = 0;
    double accel_max = 0.0;
    for (RawSample s : w.samples()) {
      s.has_gyro = with_gyro;
      const StillnessReport r = m.feed(s);
      still += r.still;
      if (r.window_full) accel_max = std::max(accel_max, r.accel_dispersion);
    }
    EXPECT_EQ(still, 0) << with_gyro;
    EXPECT_LT(accel_max, o.max_accel_dispersion);  // the accelerometer alone would pass it
  }
  // A gap over max_gap_s restarts the window; NaN samples are ignored.
  {
    StreamWriter w(sensor, 24, start_pose());
    w.hold(3.0);
    std::vector<RawSample> s = w.samples();
    for (std::size_t i = 150; i < s.size(); ++i) s[i].t_s += 0.5;
    for (std::size_t i = 40; i < 60; ++i) s[i].mag.x() = std::nan("");
    StillnessMonitor m;
    StillnessReport r;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int n = 0, refused = 0;
    for (std::size_t i = 0; i < s.size(); ++i) {
      r = m.feed(s[i]);
      refused += !r.sample_used;
      if (i < 150 && r.sample_used) sum += s[i].mag, ++n;
      if (i == 149) {
        // 150 samples of which 20 NaN: the hold since t = 0.01 s, the means without them.
        EXPECT_TRUE(r.still);
        EXPECT_EQ(r.hold_samples, 130);
        EXPECT_LT((r.mean_mag - sum / n).norm(), 1e-12);
      }
      if (i == 150) {
        EXPECT_FALSE(r.still);
      }
    }
    EXPECT_EQ(refused, 20);
    EXPECT_TRUE(r.still);  // 1.5 s after the gap: still again
    EXPECT_NEAR(r.held_s, s.back().t_s - s[150].t_s, 1e-9);
  }
}

TEST(Stillness, StillMomentsOfASlowTumble) {
  // Seed 25: 6 poses held 3 s each with 2.5-s moves between; the fourth hold is broken by a
  // jolt of 10 deg and back (0.3 s each way), which ends a hold but not the pose: its two
  // parts are merged.
  const TrueSensor sensor = true_sensor();
  StreamWriter w(sensor, 25, start_pose());
  const std::vector<Pose> poses = octahedron_pose_set().poses;
  std::vector<Eigen::Matrix3d> truth;
  for (std::size_t k = 0; k < poses.size(); ++k) {
    const Eigen::Matrix3d r = sensor_to_level(poses[k].up, 0.3 * static_cast<double>(k));
    truth.push_back(r);
    w.move_to(r, 2.5);
    w.hold(3.0);
    if (k == 3) {
      w.move_to(r * Eigen::AngleAxisd(10.0 * kDeg, Eigen::Vector3d::UnitY()).toRotationMatrix(), 0.3);
      w.move_to(r, 0.3);
      w.hold(3.0);
    }
  }
  const std::vector<StillSegment> seg = find_still_segments(w.samples());
  ASSERT_EQ(seg.size(), poses.size());
  for (std::size_t k = 0; k < seg.size(); ++k) {
    const Eigen::Vector3d true_raw = sensor.accel_d * (truth[k].transpose() * Eigen::Vector3d(0, 0, kG)) + sensor.accel_b;
    const double angle = std::acos(std::clamp(seg[k].observation.accel.normalized().dot(true_raw.normalized()), -1.0, 1.0));
    EXPECT_LT(angle / kDeg, 0.5) << k;
    EXPECT_EQ(seg[k].merged, k == 3 ? 2 : 1) << k;
    EXPECT_GE(seg[k].t_end_s - seg[k].t_start_s, 2.0);
    std::printf("[ measured ] still segment %zu: %.2f to %.2f s, %d samples, %d merged, %.3f deg from the truth\n", k,
                seg[k].t_start_s, seg[k].t_end_s, seg[k].samples, seg[k].merged, angle / kDeg);
  }
  EXPECT_EQ(find_still_moments(w.samples()).size(), poses.size());
}

// ---------------------------------------------------------------------------------------
// The guided procedure.

// The whole tumble: every pose of the set in order, moves of 2.5 s, holds of 3 s, then 1 s
// more (the computation runs on the first sample after the last pose).
std::vector<RawSample> full_tumble(std::uint32_t seed, const PoseSet& set) {
  test::Rng rng(seed + 1000);
  StreamWriter w(true_sensor(), seed, start_pose());
  w.hold(1.0);
  for (const Pose& p : set.poses) {
    w.move_to(operator_pose(p, rng), 2.5);
    w.hold(3.0);
  }
  w.hold(1.0);
  return w.samples();
}

GuidedOptions guided_options() {
  GuidedOptions o;
  o.reference = reference();
  o.calibrate.raw_units = "uT";
  return o;
}

TEST(GuidedProcedure, TwelvePoseTumbleCalibrates) {
  // Seed 31.
  const GuidedOptions options = guided_options();
  GuidedProcedure gp(options);
  const std::vector<RawSample> samples = full_tumble(31, options.poses);
  const StreamRun run = feed_all(gp, samples);
  EXPECT_EQ(count_events(run, EventKind::pose_accepted), 12);
  EXPECT_EQ(count_events(run, EventKind::pose_refused), 0);
  ASSERT_EQ(run.last.state, ProcedureState::done) << run.last.message;
  EXPECT_EQ(run.last.accepted, 12);
  EXPECT_EQ(run.last.total, 12);
  EXPECT_EQ(run.last.pose, -1);
  ASSERT_TRUE(run.last.accel && run.last.mag);
  // The accepted poses in order, each close to its target (raw directions).
  int expected = 0;
  for (const ProcedureEvent& e : run.events) {
    if (e.kind != EventKind::pose_accepted) continue;
    EXPECT_EQ(e.pose, expected++);
    EXPECT_LT(e.angle_deg, options.angle_tolerance_deg);
  }
  // Coverage: 12 icosahedron vertices with 40-deg caps cover the sphere (the largest gap,
  // a face centre, is 37.4 deg from its vertices); the poses taken are off by a few deg.
  EXPECT_GT(run.last.coverage, 0.97);

  std::vector<Eigen::Vector3d> accel_raw, mag_raw;
  for (const auto& o : gp.observations()) {
    ASSERT_TRUE(o);
    accel_raw.push_back(o->accel);
    mag_raw.push_back(o->mag);
  }
  const Calibration& ca = run.last.accel->calibration;
  const Calibration& cm = run.last.mag->calibration;
  const double sd_a = normalised_sd(ca, accel_raw, kG), sd_m = normalised_sd(cm, mag_raw, kFieldUt);
  EXPECT_LT(sd_a, 0.01);
  EXPECT_LT(sd_m, 0.01);
  EXPECT_LT(run.last.accel->quality.after.sd, 0.01);
  EXPECT_LT(run.last.mag->quality.after.sd, 0.01);
  // Against the truth: G = D^-1, o = -D^-1 b.
  const TrueSensor t = true_sensor();
  const Eigen::Matrix3d ga = t.accel_d.inverse(), gm = t.mag_d.inverse();
  const double ga_err = (ca.G - ga).cwiseAbs().maxCoeff(), oa_err = (ca.o + ga * t.accel_b).norm();
  const double gm_err = (cm.G - gm).cwiseAbs().maxCoeff(), om_err = (cm.o + gm * t.mag_b).norm();
  EXPECT_LT(ga_err, 0.01);
  EXPECT_LT(oa_err, 0.05);   // m/s^2
  EXPECT_LT(gm_err, 0.03);
  EXPECT_LT(om_err, 1.0);    // uT
  std::printf("[ measured ] 12-pose tumble (seed 31, %zu samples): accel %s (%s), mag %s (%s, %s); normalised SD "
              "accel %.5f mag %.5f; |G - D^-1| accel %.4f mag %.4f, offset error accel %.4f m/s^2 mag %.3f uT; "
              "coverage %.3f\n",
              samples.size(), std::string(to_string(run.last.accel->status)).c_str(),
              method_name(ca.method, Sensor::accel).c_str(), std::string(to_string(run.last.mag->status)).c_str(),
              method_name(cm.method, Sensor::mag).c_str(), run.last.mag->message.c_str(), sd_a, sd_m, ga_err, gm_err,
              oa_err, om_err, run.last.coverage);
}

TEST(GuidedProcedure, ReportsTheTargetAndTheWayThere) {
  const GuidedOptions options = guided_options();
  GuidedProcedure gp(options);
  const Progress& p = gp.progress();
  EXPECT_EQ(p.state, ProcedureState::waiting_for_pose);
  EXPECT_EQ(p.pose, 0);
  EXPECT_EQ(p.total, 12);
  EXPECT_LT((p.target_up - options.poses.poses[0].up).norm(), 1e-12);
  ASSERT_TRUE(p.target_heading_deg);
  EXPECT_EQ(*p.target_heading_deg, *options.poses.poses[0].heading_deg);
  EXPECT_EQ(p.target_text, "pose 1 of 12: " + describe_pose(options.poses.poses[0]));

  // Seed 32: from 90 deg away to 30 deg from pose 1's up direction, slowly (6 deg/s: never
  // still), then still there for 3 s: not the pose, not a pose taken: waiting throughout.
  const Eigen::Matrix3d target = sensor_to_level(options.poses.poses[0].up, 0.0);
  const Eigen::Matrix3d far = target * Eigen::AngleAxisd(90.0 * kDeg, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Eigen::Matrix3d near = target * Eigen::AngleAxisd(30.0 * kDeg, Eigen::Vector3d::UnitX()).toRotationMatrix();
  StreamWriter w(true_sensor(), 32, far);
  w.hold(0.5);
  w.move_to(near, 10.0);
  w.hold(3.0);
  const StreamRun run = feed_all(gp, w.samples());
  EXPECT_TRUE(run.events.empty());
  double previous = 1e9;
  for (std::size_t i = 0; i < run.progress.size(); ++i) {
    EXPECT_EQ(run.progress[i].state, ProcedureState::waiting_for_pose) << i;
    // Every second of the move (samples 50 .. 1050; the first and last seconds move only
    // 1.7 deg, too close to the noise of one sample's direction, ~0.4 deg), the angle to go
    // has shrunk.
    if (i >= 150 && i <= 950 && (i - 50) % 100 == 0) {
      EXPECT_LT(run.progress[i].angle_to_go_deg, previous) << i;
      previous = run.progress[i].angle_to_go_deg;
      std::printf("[ measured ] t %.2f s: %.1f deg to go\n", w.samples()[i].t_s, previous);
    }
  }
  // The raw accelerometer's up is off the true one by its errors, a few degrees at most.
  EXPECT_NEAR(run.last.angle_to_go_deg, 30.0, 3.0);
  EXPECT_TRUE(run.last.still);
  EXPECT_EQ(run.last.hold_progress, 0.0);
  EXPECT_TRUE(run.last.heading_to_go_deg);
}

TEST(GuidedProcedure, MovingDuringTheHoldIsRefusedThenAccepted) {
  // Seed 33: pose 1 is held for 1.3 s, jolted 20 deg away and back (0.4 s each way), then
  // held 3 s; the other poses as usual.
  const GuidedOptions options = guided_options();
  test::Rng rng(1033);
  StreamWriter w(true_sensor(), 33, start_pose());
  w.hold(1.0);
  for (std::size_t k = 0; k < options.poses.poses.size(); ++k) {
    const Eigen::Matrix3d r = operator_pose(options.poses.poses[k], rng);
    w.move_to(r, 2.5);
    if (k == 0) {
      w.hold(1.3);
      w.move_to(r * Eigen::AngleAxisd(20.0 * kDeg, Eigen::Vector3d::UnitY()).toRotationMatrix(), 0.4);
      w.move_to(r, 0.4);
    }
    w.hold(3.0);
  }
  w.hold(1.0);
  GuidedProcedure gp(options);
  const StreamRun run = feed_all(gp, w.samples());
  ASSERT_GE(run.events.size(), 2u);
  EXPECT_EQ(run.events[0].kind, EventKind::pose_refused);
  EXPECT_EQ(run.events[0].pose, 0);
  EXPECT_EQ(run.events[0].reason, "moved during the hold");
  EXPECT_EQ(run.events[1].kind, EventKind::pose_accepted);
  EXPECT_EQ(run.events[1].pose, 0);
  EXPECT_EQ(count_events(run, EventKind::pose_accepted), 12);
  EXPECT_EQ(count_events(run, EventKind::pose_refused), 1);
  EXPECT_EQ(run.last.state, ProcedureState::done) << run.last.message;
  // The refusal was reported as a state on its sample, at 1.3 + ~0.1 s into the hold.
  const auto refused = std::find_if(run.progress.begin(), run.progress.end(),
                                    [](const Progress& p) { return p.state == ProcedureState::pose_refused; });
  ASSERT_NE(refused, run.progress.end());
  std::printf("[ measured ] moved during the hold: refused at t = %.2f s (the jolt began at t = 4.80 s)\n",
              refused->last_event.t_s);
}

TEST(GuidedProcedure, APoseTakenTwiceIsRefused) {
  // Seed 34: pose 1 held (accepted), moved 40 deg away, back to 8 deg from it and held 3 s.
  const GuidedOptions options = guided_options();
  const Eigen::Matrix3d r = sensor_to_level(options.poses.poses[0].up, *options.poses.poses[0].heading_deg * kDeg);
  StreamWriter w(true_sensor(), 34, start_pose());
  w.move_to(r, 2.5);
  w.hold(3.0);
  w.move_to(r * Eigen::AngleAxisd(40.0 * kDeg, Eigen::Vector3d::UnitX()).toRotationMatrix(), 1.5);
  w.move_to(r * Eigen::AngleAxisd(8.0 * kDeg, Eigen::Vector3d::UnitX()).toRotationMatrix(), 1.5);
  w.hold(3.0);
  GuidedProcedure gp(options);
  const StreamRun run = feed_all(gp, w.samples());
  ASSERT_EQ(run.events.size(), 2u);
  EXPECT_EQ(run.events[0].kind, EventKind::pose_accepted);
  EXPECT_EQ(run.events[1].kind, EventKind::pose_refused);
  EXPECT_EQ(run.events[1].pose, 1);  // the target then
  EXPECT_EQ(run.events[1].reason, "pose already taken: 8 deg from pose 1");
  EXPECT_EQ(run.last.accepted, 1);
  EXPECT_EQ(run.last.state, ProcedureState::waiting_for_pose);
}

TEST(GuidedProcedure, NonFiniteSamplesAreRefusedAndLeaveTheMeans) {
  // Seed 31 again, with every third sample of 0.9 s of pose 3's hold (from 0.5 s into it:
  // no gap over max_gap_s) given a NaN magnetometer, and one an infinite accelerometer.
  const GuidedOptions options = guided_options();
  const std::vector<RawSample> clean = full_tumble(31, options.poses);
  std::vector<RawSample> dirty = clean;
  // Pose 3's hold: 1 s + 2 x 5.5 s + 2.5 s from the start.
  const std::size_t begin = static_cast<std::size_t>((1.0 + 2 * 5.5 + 2.5 + 0.5) * kRateHz);
  for (std::size_t i = 0; i < 30; ++i) dirty[begin + 3 * i].mag.y() = std::nan("");
  dirty[begin + 100].accel.z() = std::numeric_limits<double>::infinity();

  GuidedProcedure a(options), b(options);
  const StreamRun ra = feed_all(a, clean), rb = feed_all(b, dirty);
  EXPECT_EQ(count_events(rb, EventKind::sample_refused), 31);
  for (const ProcedureEvent& e : rb.events) {
    if (e.kind != EventKind::sample_refused) continue;
    EXPECT_EQ(e.pose, 2);
    EXPECT_TRUE(e.reason == "magnetometer reading missing or not finite" || e.reason == "accelerometer reading not finite")
        << e.reason;
  }
  ASSERT_EQ(rb.last.state, ProcedureState::done) << rb.last.message;
  EXPECT_EQ(count_events(rb, EventKind::pose_accepted), 12);
  // The hold went on without them: the same observation up to the missing samples' share.
  const Observation& oa = *a.observations()[2], &ob = *b.observations()[2];
  ASSERT_TRUE(ob.accel.allFinite() && ob.mag.allFinite() && ob.gyro.allFinite());
  EXPECT_LT((oa.mag - ob.mag).norm() / oa.mag.norm(), 1e-3);
  EXPECT_LT((oa.accel - ob.accel).norm() / oa.accel.norm(), 1e-3);
  EXPECT_FALSE(oa.mag == ob.mag);  // the NaN samples fell inside that hold
  for (std::size_t k = 0; k < 12; ++k) {
    if (k == 2) continue;
    EXPECT_TRUE(a.observations()[k]->accel == b.observations()[k]->accel) << k;
    EXPECT_TRUE(a.observations()[k]->mag == b.observations()[k]->mag) << k;
  }
}

TEST(GuidedProcedure, SkipAndRetry) {
  // Seed 35: pose 1 skipped at once, poses 2 to 12 taken: computing after the last, and the
  // next sample computes with 11 poses; pose 1 retried and taken; computed again.
  const GuidedOptions options = guided_options();
  GuidedProcedure gp(options);
  Progress p = gp.skip();
  EXPECT_EQ(p.last_event.kind, EventKind::pose_skipped);
  EXPECT_EQ(p.pose, 1);
  EXPECT_EQ(p.skipped, 1);
  test::Rng rng(1035);
  StreamWriter w(true_sensor(), 35, start_pose());
  for (std::size_t k = 1; k < 12; ++k) {
    w.move_to(operator_pose(options.poses.poses[k], rng), 2.5);
    w.hold(3.0);
  }
  StreamRun run = feed_all(gp, w.samples());
  EXPECT_EQ(count_events(run, EventKind::pose_accepted), 11);
  const auto computing = std::find_if(run.progress.begin(), run.progress.end(),
                                      [](const Progress& q) { return q.state == ProcedureState::computing; });
  ASSERT_NE(computing, run.progress.end());
  EXPECT_EQ(computing->pose, -1);
  EXPECT_EQ(computing->last_event.kind, EventKind::pose_accepted);
  EXPECT_EQ(run.last.state, ProcedureState::done) << run.last.message;
  EXPECT_EQ(run.last.accepted, 11);
  p = gp.retry(0);
  EXPECT_EQ(p.state, ProcedureState::waiting_for_pose);
  EXPECT_EQ(p.pose, 0);
  EXPECT_EQ(p.skipped, 0);
  EXPECT_EQ(gp.retry(12).message, "no pose 13 (there are 12)");
  w.samples().clear();
  w.move_to(operator_pose(options.poses.poses[0], rng), 2.5);
  w.hold(3.0);
  w.hold(0.1);
  run = feed_all(gp, w.samples());
  EXPECT_EQ(count_events(run, EventKind::pose_accepted), 1);
  ASSERT_EQ(run.last.state, ProcedureState::done) << run.last.message;
  EXPECT_EQ(run.last.accepted, 12);
  // Retrying a pose after the end drops the results until it is taken again.
  p = gp.retry(5);
  EXPECT_EQ(p.state, ProcedureState::waiting_for_pose);
  EXPECT_FALSE(p.accel);
  EXPECT_EQ(p.accepted, 11);
  // finish() computes with what is there.
  p = gp.finish();
  EXPECT_EQ(p.state, ProcedureState::done) << p.message;
}

TEST(GuidedProcedure, TooFewPosesFail) {
  GuidedProcedure gp(guided_options());
  Progress p = gp.finish();
  EXPECT_EQ(p.state, ProcedureState::failed);
  EXPECT_EQ(p.message, "no pose taken");
  GuidedOptions empty = guided_options();
  empty.poses.poses.clear();
  EXPECT_EQ(GuidedProcedure(empty).progress().state, ProcedureState::failed);
}

}  // namespace
}  // namespace physiod::calibration
