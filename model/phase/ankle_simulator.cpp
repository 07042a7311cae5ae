// The scripted ankle-IMU session: knots of the quintic Hermite splines, their analytic
// derivatives, the sensor model and the ground truth (ankle_simulator.h).
#include "model/phase/ankle_simulator.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <numbers>
#include <random>

namespace physiod::phase {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kDiffStep_s = 1e-5;  // central difference of the body rate (angular acceleration)
constexpr int kChannels = 6;  // ankle x, y, z (m), yaw, pitch, roll (rad)
using Vec6 = Eigen::Matrix<double, kChannels, 1>;

// A knot: value and rate of every channel; the second derivative is zero at every knot.
struct Knot {
  double t_s;
  Vec6 x;
  Vec6 v;
};

// Value, rate and second derivative of the channels at t (quintic Hermite with zero end
// accelerations: x0 H0 + T v0 H1 + T v1 H4 + x1 H5).
struct Pose {
  Vec6 x, v, a;
};

using Knots = std::deque<Knot>;

Pose evaluate(const Knots& knots, double t) {
  auto it = std::upper_bound(knots.begin(), knots.end(), t, [](double tt, const Knot& k) { return tt < k.t_s; });
  if (it == knots.begin()) return {knots.front().x, Vec6::Zero(), Vec6::Zero()};
  if (it == knots.end()) return {knots.back().x, Vec6::Zero(), Vec6::Zero()};
  const Knot& k1 = *it;
  const Knot& k0 = *(it - 1);
  const double T = k1.t_s - k0.t_s, u = (t - k0.t_s) / T;
  const double u2 = u * u, u3 = u2 * u, u4 = u3 * u, u5 = u4 * u;
  const double h0 = 1 - 10 * u3 + 15 * u4 - 6 * u5, d0 = -30 * u2 + 60 * u3 - 30 * u4, s0 = -60 * u + 180 * u2 - 120 * u3;
  const double h1 = u - 6 * u3 + 8 * u4 - 3 * u5, d1 = 1 - 18 * u2 + 32 * u3 - 15 * u4, s1 = -36 * u + 96 * u2 - 60 * u3;
  const double h4 = -4 * u3 + 7 * u4 - 3 * u5, d4 = -12 * u2 + 28 * u3 - 15 * u4, s4 = -24 * u + 84 * u2 - 60 * u3;
  const double h5 = 1 - h0, d5 = -d0, s5 = -s0;
  Pose p;
  p.x = k0.x * h0 + k0.v * (T * h1) + k1.v * (T * h4) + k1.x * h5;
  p.v = (k0.x * d0 + k0.v * (T * d1) + k1.v * (T * d4) + k1.x * d5) / T;
  p.a = (k0.x * s0 + k0.v * (T * s1) + k1.v * (T * s4) + k1.x * s5) / (T * T);
  return p;
}

Eigen::Matrix3d rz(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }
Eigen::Matrix3d ry(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).toRotationMatrix(); }
Eigen::Matrix3d rx(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix(); }

// Shank attitude and its body-frame angular rate from yaw, pitch, roll and their rates.
Eigen::Matrix3d shank_attitude(const Vec6& x) { return rz(x(3)) * ry(x(4)) * rx(x(5)); }
Eigen::Vector3d shank_rate_body(const Vec6& x, const Vec6& v) {
  const Eigen::Matrix3d Rx = rx(x(5)), Ry = ry(x(4));
  return (Ry * Rx).transpose() * Eigen::Vector3d(0, 0, v(3)) + Rx.transpose() * Eigen::Vector3d(0, v(4), 0) +
         Eigen::Vector3d(v(5), 0, 0);
}

// mt19937 with uniform and normal made here (the same numbers with every library).
class Noise {
 public:
  explicit Noise(std::uint32_t seed) : gen_(seed) {}
  double uniform() { return (static_cast<double>(gen_()) + 0.5) / 4294967296.0; }
  double normal() {
    const double a = uniform(), b = uniform();
    return std::sqrt(-2.0 * std::log(a)) * std::cos(2.0 * std::numbers::pi * b);
  }
  Eigen::Vector3d normal3(double sd) { return {sd * normal(), sd * normal(), sd * normal()}; }

 private:
  std::mt19937 gen_;
};

bool positive(double v) { return v > 0 && std::isfinite(v); }

// Builds the knots of the script.
class Choreographer {
 public:
  Choreographer(const AnkleSimulatorOptions& o, Noise& noise) : o_(o), noise_(noise) {
    pitch_a_ = o.stance_pitch_start_deg * kDeg;
    pitch_b_ = pitch_a_ + o.stance_rotation_deg * kDeg;
    roll_a_ = -0.5 * o.stance_roll_deg * kDeg;
    roll_b_ = -roll_a_;
    knots_.push_back({0.0, Vec6::Zero(), Vec6::Zero()});
  }

  void stand(double duration_s) {
    to_upright();
    t_ += duration_s;
    push(t_, ankle_, yaw_, 0.0, 0.0, Vec6::Zero());
    just_stood_ = true;
  }

  void stride(SegmentKind kind, double dyaw) {
    const double rise = o_.stair_rise_m * o_.steps_per_stride, run = o_.stair_tread_m * o_.steps_per_stride;
    double cycle = o_.level_cycle_s, dz = 0.0, length = o_.level_stride_m;
    StrideClass cls = StrideClass::level;
    if (kind == SegmentKind::ascend) cycle = o_.ascent_cycle_s, dz = rise, length = run, cls = StrideClass::ascent;
    if (kind == SegmentKind::descend) cycle = o_.descent_cycle_s, dz = -rise, length = run, cls = StrideClass::descent;
    if (kind == SegmentKind::turn) cycle = o_.turn_cycle_s, length = o_.landing_stride_m;
    cycle *= 1.0 + o_.jitter * (2.0 * noise_.uniform() - 1.0);
    const double t_stance = cycle * o_.stance_fraction, t_swing = cycle - t_stance;
    const double w_pitch = (pitch_b_ - pitch_a_) / t_stance, w_roll = (roll_b_ - roll_a_) / t_stance;

    // Stance: from upright (the first stride after standing) or from the last heel strike.
    t_ += t_stance;
    Vec6 v = Vec6::Zero();
    v(4) = w_pitch;
    v(5) = w_roll;
    push(t_, ankle_, yaw_, pitch_b_, roll_b_, v);
    upright_ = false;

    // Swing, through a mid-swing knot (minimum-jerk peak speed 1.875 x mean speed).
    const double t_off = t_;
    const double heading = yaw_ + 0.5 * dyaw;
    const Eigen::Vector3d step(length * std::cos(heading), length * std::sin(heading), dz);
    const Eigen::Vector3d target = ankle_ + step;
    Eigen::Vector3d mid = ankle_ + 0.5 * step;
    mid.z() = std::max(ankle_.z(), target.z()) + o_.clearance_m;
    Vec6 vm = Vec6::Zero();
    vm.head<2>() = 1.875 * step.head<2>() / t_swing;
    vm(3) = 1.875 * dyaw / t_swing;
    vm(4) = -o_.swing_peak_rate_rads;
    vm(5) = -1.875 * (roll_b_ - roll_a_) / t_swing;
    push(t_ + 0.5 * t_swing, mid, yaw_ + 0.5 * dyaw, 0.5 * (pitch_a_ + pitch_b_), 0.0, vm);
    t_ += t_swing;
    yaw_ += dyaw;
    ankle_ = target;
    push(t_, ankle_, yaw_, pitch_a_, roll_a_, v);
    strides_.push_back({t_off, t_, dz, std::hypot(step.x(), step.y()), cls});
    after_stand_.push_back(just_stood_);
    just_stood_ = false;
  }

  // Ends standing (1 s) unless the script did.
  void finish() {
    if (!upright_ || !just_stood_) stand(1.0);
  }

  double time_s() const { return t_; }
  const Knots& knots() const { return knots_; }

  // Drops the knots and the truth no sample at or after t_s needs (the stream's memory
  // stays bounded): the knots before the last one at or before t_s - kDiffStep_s, and
  // the strides (the stream keeps no ground truth).
  void forget_before(double t_s) {
    while (knots_.size() > 2 && knots_[1].t_s < t_s - kDiffStep_s) knots_.pop_front();
    strides_.clear();
    after_stand_.clear();
  }
  const std::vector<TrueStride>& strides() const { return strides_; }

  // Phase segments: standing from the last heel strike before a stand (or 0) to the next
  // toe-off (or the end); between strides of different classes, the middle of the stance.
  std::vector<TruePhase> phases() const {
    std::vector<TruePhase> out;
    auto add = [&](double t0, double t1, ExercisePhase p) {
      if (!out.empty() && out.back().phase == p) {
        out.back().t_end_s = t1;
      } else {
        out.push_back({t0, t1, p});
      }
    };
    double t = 0.0;
    for (std::size_t i = 0; i < strides_.size(); ++i) {
      const TrueStride& s = strides_[i];
      const ExercisePhase p = phase_of(s.stride_class);
      if (i == 0 || after_stand_[i]) {
        add(t, s.t_start_s, ExercisePhase::rest);
        t = s.t_start_s;
      }
      const bool last_of_run = i + 1 == strides_.size() || after_stand_[i + 1] ||
                               strides_[i + 1].stride_class != s.stride_class;
      if (!last_of_run) continue;
      const bool to_stand = i + 1 == strides_.size() || after_stand_[i + 1];
      const double t_end = to_stand ? s.t_end_s : 0.5 * (s.t_end_s + strides_[i + 1].t_start_s);
      add(t, t_end, p);
      t = t_end;
    }
    add(t, t_, ExercisePhase::rest);
    return out;
  }

 private:
  void push(double t, const Eigen::Vector3d& ankle, double yaw, double pitch, double roll, const Vec6& v) {
    Vec6 x;
    x << ankle, yaw, pitch, roll;
    knots_.push_back({t, x, v});
  }
  // After a heel strike, the stance ends with the shank upright and still.
  void to_upright() {
    if (upright_) return;
    const double t_stance = o_.level_cycle_s * o_.stance_fraction;
    t_ += t_stance;
    push(t_, ankle_, yaw_, 0.0, 0.0, Vec6::Zero());
    upright_ = true;
  }

  const AnkleSimulatorOptions& o_;
  Noise& noise_;
  Knots knots_;
  std::vector<TrueStride> strides_;
  std::vector<bool> after_stand_;
  double t_ = 0.0, yaw_ = 0.0;
  double pitch_a_, pitch_b_, roll_a_, roll_b_;
  Eigen::Vector3d ankle_ = Eigen::Vector3d::Zero();
  bool upright_ = true;
  bool just_stood_ = true;
};

// The sensor on the shank: what it reads at t from the knots (exact kinematics, then
// bias and noise; the header's equations).
class SensorModel {
 public:
  explicit SensorModel(const AnkleSimulatorOptions& o)
      : o_(o),
        mount_(rz(o.mount_yaw_deg * kDeg) * ry(o.mount_pitch_deg * kDeg) * rx(o.mount_roll_deg * kDeg)),
        field_nav_(o.field_uT * Eigen::Vector3d(std::cos(o.inclination_deg * kDeg), 0.0,
                                                -std::sin(o.inclination_deg * kDeg))) {}

  ImuSample sense(const Knots& knots, double t, Noise& noise) const {
    const Pose p = evaluate(knots, t);
    const Eigen::Matrix3d R = shank_attitude(p.x);
    const Eigen::Vector3d w = shank_rate_body(p.x, p.v);
    const Pose pm = evaluate(knots, t - kDiffStep_s), pp = evaluate(knots, t + kDiffStep_s);
    const Eigen::Vector3d alpha = (shank_rate_body(pp.x, pp.v) - shank_rate_body(pm.x, pm.v)) / (2 * kDiffStep_s);
    const Eigen::Vector3d& r = o_.sensor_offset_m;
    // Sensor acceleration: ankle + R (alpha x r + w x (w x r)) (rigid shank, body-frame rates).
    const Eigen::Vector3d a_sensor = p.a.head<3>() + R * (alpha.cross(r) + w.cross(w.cross(r)));
    const Eigen::Matrix3d Rs = R * mount_;
    ImuSample s;
    s.t_s = t;
    s.accel_mps2 = Rs.transpose() * (a_sensor + o_.gravity_mps2 * Eigen::Vector3d::UnitZ()) + o_.accel_bias_mps2 +
                   noise.normal3(o_.accel_noise_mps2);
    s.gyro_rads = mount_.transpose() * w + o_.gyro_bias_rads + noise.normal3(o_.gyro_noise_rads);
    s.field_uT = Rs.transpose() * field_nav_ + o_.field_bias_uT + noise.normal3(o_.field_noise_uT);
    return s;
  }

 private:
  const AnkleSimulatorOptions& o_;
  Eigen::Matrix3d mount_;
  Eigen::Vector3d field_nav_;
};

}  // namespace

std::string validate(const AnkleSimulatorOptions& o) {
  if (!(o.rate_hz >= 40.0 && o.rate_hz <= 1125.0))
    return "rate_hz must lie in [40, 1125] (the detector's least rate to the ICM-20948's greatest)";
  for (double v : {o.stair_rise_m, o.stair_tread_m, o.level_stride_m, o.landing_stride_m, o.level_cycle_s,
                   o.ascent_cycle_s, o.descent_cycle_s, o.turn_cycle_s, o.gravity_mps2})
    if (!positive(v)) return "stair sizes, stride lengths, cycle durations and gravity must be positive and finite";
  if (o.steps_per_stride < 1) return "steps_per_stride must be at least 1";
  if (!(o.stance_fraction > 0.2 && o.stance_fraction < 0.8)) return "stance_fraction must lie in (0.2, 0.8)";
  if (!(o.jitter >= 0.0 && o.jitter < 0.5)) return "jitter must lie in [0, 0.5)";
  if (!(o.clearance_m >= 0.0 && std::isfinite(o.clearance_m))) return "clearance_m must be >= 0";
  for (double v : {o.turn_deg, o.stance_pitch_start_deg, o.stance_rotation_deg, o.stance_roll_deg,
                   o.swing_peak_rate_rads, o.mount_roll_deg, o.mount_pitch_deg, o.mount_yaw_deg, o.field_uT,
                   o.inclination_deg})
    if (!std::isfinite(v)) return "angles, rates and the field must be finite";
  if (!o.sensor_offset_m.allFinite() || !o.accel_bias_mps2.allFinite() || !o.gyro_bias_rads.allFinite() ||
      !o.field_bias_uT.allFinite())
    return "the sensor offset and the biases must be finite";
  for (double v : {o.accel_noise_mps2, o.gyro_noise_rads, o.field_noise_uT})
    if (!(v >= 0.0 && std::isfinite(v))) return "noise sds must be >= 0 and finite";
  return {};
}

SimulatedSession simulate_ankle_session(const std::vector<SessionSegment>& script,
                                        const AnkleSimulatorOptions& o) {
  SimulatedSession out;
  out.message = validate(o);
  if (!out.message.empty()) return out;
  if (script.empty()) {
    out.message = "the script is empty";
    return out;
  }
  Noise noise(o.seed);
  Choreographer c(o, noise);
  for (const SessionSegment& s : script) {
    if (s.kind == SegmentKind::stand) {
      if (!positive(s.duration_s)) {
        out.message = "a stand needs a positive duration_s";
        return out;
      }
      c.stand(s.duration_s);
      continue;
    }
    if (s.strides < 1) {
      out.message = "a walking segment needs at least one stride";
      return out;
    }
    const double dyaw = s.kind == SegmentKind::turn ? o.turn_deg * kDeg / s.strides : 0.0;
    for (int i = 0; i < s.strides; ++i) c.stride(s.kind, dyaw);
  }
  c.finish();
  out.duration_s = c.time_s();
  out.strides = c.strides();
  out.phases = c.phases();

  const SensorModel sensor(o);
  const auto n = static_cast<long>(std::floor(out.duration_s * o.rate_hz)) + 1;
  out.samples.reserve(static_cast<std::size_t>(n));
  for (long k = 0; k < n; ++k) out.samples.push_back(sensor.sense(c.knots(), static_cast<double>(k) / o.rate_hz, noise));
  out.ok = true;
  return out;
}

struct AnkleStream::State {
  explicit State(const AnkleSimulatorOptions& o)
      : options(o), jitter(o.seed), sensor_noise(o.seed + 1), choreographer(options, jitter), sensor(options) {}
  const AnkleSimulatorOptions options;  // before the members that refer to it
  Noise jitter, sensor_noise;
  Choreographer choreographer;
  SensorModel sensor;
  long next_k = 0;
};

AnkleStream::AnkleStream(const AnkleSimulatorOptions& options) : state_(std::make_unique<State>(options)) {}
AnkleStream::AnkleStream(AnkleStream&&) noexcept = default;
AnkleStream& AnkleStream::operator=(AnkleStream&&) noexcept = default;
AnkleStream::~AnkleStream() = default;

bool AnkleStream::append(const SessionSegment& s) {
  Choreographer& c = state_->choreographer;
  if (s.kind == SegmentKind::stand) {
    if (!positive(s.duration_s)) return false;
    c.stand(s.duration_s);
    return true;
  }
  if (s.strides < 1) return false;
  const double dyaw = s.kind == SegmentKind::turn ? state_->options.turn_deg * kDeg / s.strides : 0.0;
  for (int i = 0; i < s.strides; ++i) c.stride(s.kind, dyaw);
  return true;
}

double AnkleStream::planned_until_s() const { return state_->choreographer.time_s(); }

bool AnkleStream::next(ImuSample& out) {
  const double t = static_cast<double>(state_->next_k) / state_->options.rate_hz;
  // The central difference looks kDiffStep_s ahead: it must stay inside the planned knots.
  if (t + kDiffStep_s >= planned_until_s()) return false;
  state_->choreographer.forget_before(t);
  out = state_->sensor.sense(state_->choreographer.knots(), t, state_->sensor_noise);
  ++state_->next_k;
  return true;
}

void AnkleStream::skip_to(double t_s) {
  const auto k = static_cast<long>(std::ceil(t_s * state_->options.rate_hz));
  if (k <= state_->next_k) return;
  state_->next_k = k;
  state_->choreographer.forget_before(static_cast<double>(k) / state_->options.rate_hz);
}

std::vector<SessionSegment> stair_session_script(int flights, int strides_per_flight) {
  std::vector<SessionSegment> s;
  s.push_back({SegmentKind::stand, 5.0, 0});
  s.push_back({SegmentKind::level, 0.0, 10});
  for (int f = 0; f < flights; ++f) {
    s.push_back({SegmentKind::ascend, 0.0, strides_per_flight});
    if (f + 1 < flights) s.push_back({SegmentKind::turn, 0.0, 2});
  }
  s.push_back({SegmentKind::stand, 4.0, 0});
  for (int f = 0; f < flights; ++f) {
    s.push_back({SegmentKind::descend, 0.0, strides_per_flight});
    if (f + 1 < flights) s.push_back({SegmentKind::turn, 0.0, 2});
  }
  s.push_back({SegmentKind::level, 0.0, 10});
  s.push_back({SegmentKind::stand, 5.0, 0});
  return s;
}

}  // namespace physiod::phase
