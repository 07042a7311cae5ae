// Acceptance bounds and the coach's failure sentences (see the header).
#include "model/calibration/acceptance.h"
#include "model/calibration/quality.h"

#include <array>
#include <cctype>
#include <cmath>
#include <numbers>
#include <utility>

#include "model/common/units.h"
#include "model/text/number_format.h"

namespace physiod::calibration {
namespace {

// A fraction as a percentage: whole percents from 10 % on, one decimal below.
std::string percent(double fraction) {
  const double p = 100.0 * std::abs(fraction);
  return text::fixed(p, p >= 10.0 ? 0 : 1) + " %";
}

// A bound given as a fraction, as a percentage without trailing zeros ("2 %").
std::string limit_percent(double fraction) { return text::significant(100.0 * fraction) + " %"; }

bool same_word(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(a[i])) != std::tolower(static_cast<unsigned char>(b[i]))) return false;
  return true;
}

std::string reference_text(double value, Sensor s) {
  return s == Sensor::mag ? text::fixed(value, 1) + " uT" : text::fixed(value, 2) + " m/s^2";
}

}  // namespace

std::optional<double> to_calibrated_unit_factor(std::string_view raw_units, Sensor sensor) {
  static constexpr std::array<std::pair<std::string_view, double>, 9> kMag = {{
      {"uT", 1.0}, {"\xC2\xB5T", 1.0}, {"microtesla", 1.0}, {"nT", 1e-3}, {"mT", 1e3},
      {"gauss", 100.0}, {"G", 100.0}, {"mG", 0.1}, {"milligauss", 0.1},
  }};
  static constexpr std::array<std::pair<std::string_view, double>, 5> kAccel = {{
      {"m/s^2", 1.0}, {"m/s2", 1.0}, {"mps2", 1.0}, {"g", kStandardGravity_mps2}, {"mg", 1e-3 * kStandardGravity_mps2},
  }};
  // Case matters where it tells units apart (mT / T, mG / G); otherwise any case.
  if (sensor == Sensor::mag) {
    for (const auto& [name, factor] : kMag)
      if (raw_units == name) return factor;
    for (const auto& [name, factor] : kMag)
      if (name.size() > 2 && same_word(raw_units, name)) return factor;
    return std::nullopt;
  }
  for (const auto& [name, factor] : kAccel)
    if (same_word(raw_units, name)) return factor;
  return std::nullopt;
}

std::vector<std::string> check_acceptance(const CalibrationResult& result, const Reference& ref,
                                          const AcceptanceBounds& bounds) {
  std::vector<std::string> failures;
  if (result.status != Status::ok && result.status != Status::fallback && result.status != Status::not_converged) {
    failures.push_back(result.message);
    return failures;
  }
  const Calibration& c = result.calibration;
  const Quality& q = result.quality;
  const bool mag = c.sensor == Sensor::mag;
  const double reference = mag ? ref.field_uT : ref.g_mps2;
  if (result.status == Status::not_converged)
    failures.push_back("the fit did not converge; repeat the poses, each held still: " + result.message);

  if (q.after.sd > bounds.max_magnitude_sd)
    failures.push_back(std::string(mag ? "hold each pose still, away from metal" : "hold each pose still") +
                       ": magnitude spread " + percent(q.after.sd) + " (limit " + limit_percent(bounds.max_magnitude_sd) + ")");

  if (const auto factor = to_calibrated_unit_factor(c.raw_units, c.sensor); factor && q.raw_field_mean > 0.0) {
    const double deviation = q.raw_field_mean * *factor / reference - 1.0;
    if (std::abs(deviation) > bounds.max_raw_field_deviation) {
      const std::string how = percent(deviation) + (deviation > 0.0 ? " above" : " below") + " the expected " +
                              reference_text(reference, c.sensor);
      failures.push_back(mag ? "move away from metal: the field is " + how
                             : "check the accelerometer's unit and range setting: it reads " + how);
    }
  }

  const bool inclination_method = c.method == Method::ical6 || c.method == Method::ical9 || c.method == Method::ical12 ||
                                  c.method == Method::combined;
  if (mag && inclination_method && std::abs(q.after.mean - 1.0) > bounds.max_mean_magnitude_deviation)
    failures.push_back("check the location and date, or repeat the poses with more varied headings: the calibrated field "
                       "is " + percent(q.after.mean - 1.0) + (q.after.mean > 1.0 ? " above" : " below") +
                       " the expected " + reference_text(reference, c.sensor));

  if (mag && q.inclination_error_rms_deg > bounds.max_inclination_rms_deg)
    failures.push_back("the inclination is " + text::fixed(q.inclination_error_rms_deg, 1) + " deg off (rms) the expected " +
                       text::fixed(ref.inclination_rad * kDegPerRad, 1) +
                       " deg: check the location and date, and keep away from steel");

  const double offset = c.o.norm();
  if (mag && offset > bounds.max_mag_offset_in_field * reference)
    failures.push_back("remove the magnet or steel next to the sensor: the fitted offset is " + text::fixed(offset, 0) +
                       " uT, " + text::fixed(offset / reference, 1) + " times the expected field of " +
                       reference_text(reference, c.sensor) + " (limit " + text::significant(bounds.max_mag_offset_in_field) +
                       " times)");
  if (!mag && offset > bounds.max_accel_offset_in_g * kStandardGravity_mps2)
    failures.push_back("check the accelerometer's unit and range setting: its offset is " +
                       text::fixed(offset / kStandardGravity_mps2, 2) + " g (limit " +
                       text::significant(bounds.max_accel_offset_in_g) + " g)");

  if (q.condition_number > bounds.max_condition_number)
    failures.push_back("use clearly different poses (the guided set): they determine the calibration poorly, condition "
                       "number " + text::significant(q.condition_number, 3) + " (limit " +
                       text::significant(bounds.max_condition_number, 3) + ")");
  return failures;
}

}  // namespace physiod::calibration
