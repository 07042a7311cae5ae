// Virtual athlete (see virtual_athlete.h for the model and its sources).
#include "model/kinetics/virtual_athlete.h"

#include <algorithm>
#include <cmath>

namespace physiod::kinetics {

namespace {

constexpr double kDt = 0.1;             // integration step, s
constexpr double kMlPerKgMinPerMet = 3.5;
constexpr double kRerRest = 0.82, kRerMax = 1.0;

}  // namespace

void VirtualAthlete::Lag::step(double target, double dt_s) {
  // Delay line of td_s / dt samples, then the exact discretisation of dx/dt = (u - x) / tau.
  if (line.empty()) line.assign(std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(td_s / dt_s))), 0.0);
  const double delayed = line[head];
  line[head] = target;
  head = (head + 1) % line.size();
  const double a = std::exp(-dt_s / tau_s);
  value = a * value + (1.0 - a) * delayed;
}

VirtualAthlete::VirtualAthlete(const AthleteOptions& options)
    : options_(options),
      rng_(options.seed),
      hr_max_(208.0 - 0.7 * options.age_years),
      vo2_rest_(1.3 * kMlPerKgMinPerMet * options.mass_kg),
      vo2_max_(options.vo2max_ml_kg_min * options.mass_kg),
      vo2_{15.0, 30.0},
      vco2_{18.0, 45.0},
      hr_{5.0, 25.0} {
  next_breath_s_ = rng_.uniform(2.0, 4.0);
}

double VirtualAthlete::met(ExercisePhase p) const {
  switch (p) {
    case ExercisePhase::rest: return 1.3;
    case ExercisePhase::descending: return 3.5;
    case ExercisePhase::level: return 3.5;
    case ExercisePhase::ascending: return 8.8;
  }
  return 1.3;
}

// The lags carry the fraction r in [0, 1] of the way from rest to VO2max (the targets),
// so that one set of time constants serves every phase and every body mass.
double VirtualAthlete::vo2_ml_min() const { return vo2_rest_ + (vo2_max_ - vo2_rest_) * vo2_.value; }

double VirtualAthlete::vco2_ml_min() const {
  const double r = std::clamp(vco2_.value, 0.0, 1.0);
  const double vo2 = vo2_rest_ + (vo2_max_ - vo2_rest_) * vco2_.value;
  return vo2 * (kRerRest + (kRerMax - kRerRest) * r);
}

double VirtualAthlete::hr_bpm() const { return options_.hr_rest_bpm + (hr_max_ - options_.hr_rest_bpm) * hr_.value; }

signal::BreathRecord VirtualAthlete::breathe() {
  signal::BreathRecord b;
  b.t_s = t_s_;
  const double interval_s = t_s_ - last_breath_s_;
  double scale = 1.0;
  if (options_.artefacts) {
    const double u = rng_.uniform();
    if (u < 0.01) scale = 2.0 + rng_.uniform();            // cough
    else if (u < 0.02) scale = 0.2 + 0.2 * rng_.uniform();  // swallowed breath
  }
  const double vo2 = vo2_ml_min() * scale * (1.0 + 0.06 * rng_.normal());
  const double vco2 = vco2_ml_min() * scale * (1.0 + 0.06 * rng_.normal());
  b.vo2_ml_min = std::max(vo2, 1.0);
  b.vco2_ml_min = std::max(vco2, 1.0);
  b.hr_bpm = hr_bpm() + 1.5 * rng_.normal();
  b.rf_bpm = 60.0 / std::max(interval_s, 0.5);
  // Expired CO2 fraction ~3.5 %: VE (l/min) = VCO2 / (10 * FeCO2 %).
  b.feco2_pct = 3.5 + 0.1 * rng_.normal();
  b.ve_l_min = *b.vco2_ml_min / (10.0 * *b.feco2_pct);
  b.vt_l = *b.ve_l_min / *b.rf_bpm;
  b.feo2_pct = 16.5 + 0.1 * rng_.normal();
  b.rer = *b.vco2_ml_min / *b.vo2_ml_min;
  return b;
}

std::vector<signal::BreathRecord> VirtualAthlete::advance_to(double t_s, ExercisePhase phase) {
  phase_ = phase;
  std::vector<signal::BreathRecord> out;
  const double target = std::clamp((met(phase_) * kMlPerKgMinPerMet * options_.mass_kg - vo2_rest_) /
                                       (vo2_max_ - vo2_rest_), 0.0, 1.0);
  while ((static_cast<double>(steps_) + 1.0) * kDt <= t_s + 1e-9) {
    t_s_ = static_cast<double>(++steps_) * kDt;  // a count, so that t_s has no drift
    vo2_.step(target, kDt);
    vco2_.step(target, kDt);
    hr_.step(target, kDt);
    if (t_s_ >= next_breath_s_) {
      out.push_back(breathe());
      last_breath_s_ = t_s_;
      next_breath_s_ = t_s_ + rng_.uniform(2.0, 4.0);
    }
  }
  return out;
}

}  // namespace physiod::kinetics
