// Mass normalisation and RER of breath series.
#include "model/signal/gas_exchange.h"

#include <cmath>
#include <utility>

namespace physiod::signal {
namespace {

Derived derived_fail(GasStatus s, std::string message) {
  Derived d;
  d.status = s;
  d.message = std::move(message);
  return d;
}

}  // namespace

Derived per_kg(const Series& s, double body_mass_kg) {
  if (!(body_mass_kg > 0.0) || !std::isfinite(body_mass_kg))
    return derived_fail(GasStatus::bad_mass, "the body mass must be a positive number of kilograms");
  if (const Resampled c = check_series(s); c.status != ResampleStatus::ok) return derived_fail(GasStatus::bad_series, c.message);
  Derived d;
  d.series.t_s = s.t_s;
  d.series.value.reserve(s.value.size());
  for (double v : s.value) d.series.value.push_back(v / body_mass_kg);
  return d;
}

Derived respiratory_exchange_ratio(const Series& vco2, const Series& vo2) {
  for (const auto& [s, name] : {std::pair{&vco2, "VCO2"}, std::pair{&vo2, "VO2"}})
    if (const Resampled c = check_series(*s); c.status != ResampleStatus::ok)
      return derived_fail(GasStatus::bad_series, std::string(name) + ": " + c.message);
  Derived d;
  std::size_t j = 0;  // both sorted: a merge walk over the times
  for (std::size_t i = 0; i < vco2.t_s.size(); ++i) {
    while (j < vo2.t_s.size() && vo2.t_s[j] < vco2.t_s[i]) ++j;
    if (j == vo2.t_s.size()) break;
    if (vo2.t_s[j] != vco2.t_s[i]) continue;
    if (!(vo2.value[j] > 0.0))
      return derived_fail(GasStatus::non_positive_vo2, "VO2 is not positive at t = " + std::to_string(vo2.t_s[j]) + " s");
    d.series.t_s.push_back(vco2.t_s[i]);
    d.series.value.push_back(vco2.value[i] / vo2.value[j]);
  }
  if (d.series.t_s.empty()) return derived_fail(GasStatus::no_common_breaths, "VCO2 and VO2 share no breath time");
  return d;
}

}  // namespace physiod::signal
