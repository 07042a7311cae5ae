// Derived gas-exchange channels: mass normalisation (METHOD.md section 2: VO2 and VCO2 in
// ml/min divided by body mass give ml/min/kg, the seed's V_d O2) and the respiratory
// exchange ratio RER = VCO2 / VO2 (dimensionless, per breath).
// Pure: value types in and out.
#pragma once

#include <string>

#include "model/signal/resample.h"

namespace physiod::signal {

enum class GasStatus { ok, bad_mass, bad_series, no_common_breaths, non_positive_vo2 };

struct Derived {
  GasStatus status = GasStatus::ok;
  std::string message;
  Series series;
};

// value_ml_min / body_mass_kg at each sample (ml/min -> ml/min/kg). bad_mass unless the
// mass is a positive finite number of kilograms.
Derived per_kg(const Series& s_ml_min, double body_mass_kg);

// VCO2 / VO2 at the breaths both series have (equal times; an analyser reports both per
// breath). no_common_breaths when they share none; non_positive_vo2 when VO2 <= 0 at one.
Derived respiratory_exchange_ratio(const Series& vco2_ml_min, const Series& vo2_ml_min);

}  // namespace physiod::signal
