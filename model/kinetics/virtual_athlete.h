// A virtual athlete on a stair session, for simulators: heart rate, VO2 and VCO2 respond
// to the exercise phase with a delay and a time constant, and breaths come out one at a
// time, jittered and noisy like a breath-by-breath analyser's. Pure and deterministic:
// the same seed and the same phase schedule give the same breaths (model/common/rng.h:
// with every standard library).
//
// Model (per channel x in {VO2, VCO2, HR}): x(t) = x_rest + (x_ss(phase) - x_rest) * r(t),
// r the output of a first-order lag with time constant tau_x driven by the phase's target
// delayed by TD_x: the mono-exponential with delay of seed eq. 2.1, on- and off-kinetics
// alike. Steady states, per kg of body mass (Ainsworth et al. 2011, Compendium of Physical
// Activities: stair ascent ~8.8 MET, descent ~3.5 MET, level walking ~3.5 MET, standing
// ~1.3 MET; 1 MET = 3.5 ml/kg/min): VO2_ss = MET * 3.5 * mass. HR by the fraction of VO2
// reserve (Swain and Leutholtz 1997: %HRR ~ %VO2R), HRmax = 208 - 0.7 age (Tanaka et al.
// 2001), HR_rest and VO2max options (65 bpm and 45 ml/kg/min by default: a climb then
// holds HR near 77 % of HRmax; 70 bpm and 38 ml/kg/min, a less fit athlete, near 86 %).
// RER rises from 0.82 at rest to 1.0 at VO2max.
// Time constants: VO2 TD 15 s, tau 30 s; VCO2 TD 18 s, tau 45 s (CO2 stores slow it);
// HR TD 5 s, tau 25 s.
//
// Breaths: intervals uniform in [2, 4] s; multiplicative noise of 6 % SD on VO2 and VCO2,
// 1.5 bpm on HR; artefacts with probability 1 % each: a cough (VO2, VCO2 x 2 to 3) and a
// swallowed breath (x 0.2 to 0.4). Rf, VT, VE, FeO2, FeCO2 follow from them.
#pragma once

#include <cstdint>
#include <vector>

#include "model/common/exercise_phase.h"
#include "model/common/rng.h"
#include "model/signal/breath_record.h"

namespace physiod::kinetics {

struct AthleteOptions {
  double age_years = 30.0;
  double mass_kg = 70.0;
  double vo2max_ml_kg_min = 45.0;  // aerobic capacity: the fitter, the lower HR for a given effort
  double hr_rest_bpm = 65.0;
  std::uint32_t seed = 1;
  bool artefacts = true;
};

class VirtualAthlete {
 public:
  explicit VirtualAthlete(const AthleteOptions& options);

  // Advances the athlete to session time t_s (s, >= the current time) in the given phase
  // (applied from now on) and returns the breaths that ended meanwhile, in order.
  std::vector<signal::BreathRecord> advance_to(double t_s, ExercisePhase phase);

  double time_s() const { return t_s_; }
  double hr_max_bpm() const { return hr_max_; }
  // The noise-free state now (for tests and dashboards).
  double vo2_ml_min() const;
  double vco2_ml_min() const;
  double hr_bpm() const;

 private:
  struct Lag {  // first-order lag with an input delay (the delay line holds 0.1-s samples)
    double td_s, tau_s, value = 0.0;
    std::vector<double> line;
    std::size_t head = 0;
    void step(double target, double dt_s);
  };
  double met(ExercisePhase p) const;
  signal::BreathRecord breathe();

  AthleteOptions options_;
  Rng rng_;
  long steps_ = 0;  // integration steps of 0.1 s so far
  double t_s_ = 0.0, next_breath_s_ = 0.0, last_breath_s_ = 0.0;
  double hr_max_, vo2_rest_, vo2_max_;
  ExercisePhase phase_ = ExercisePhase::rest;
  Lag vo2_, vco2_, hr_;
};

}  // namespace physiod::kinetics
