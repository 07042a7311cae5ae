// The calibration references (see calibration_reference.h).
#include "api/calibration_reference.h"

#include <chrono>
#include <iomanip>
#include <sstream>

#include "model/common/units.h"
#include "model/geomag/gravity.h"
#include "model/geomag/wmm.h"

namespace physiod::api {
namespace {

std::string fixed(double v, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

}  // namespace

std::variant<CalibrationReference, std::string> reference_of(const ReferenceRequest& a, const std::string& today) {
  CalibrationReference r;
  if (a.lat_deg && a.lon_deg) {
    const double alt_m = a.alt_m.value_or(0.0);
    r.values.g_mps2 = geomag::normal_gravity_mps2(*a.lat_deg, alt_m);
    const std::string date = a.date.value_or(today);
    const auto year = geomag::decimal_year_from_iso(date);
    if (!year) return "bad date '" + date + "' (want a calendar date YYYY-MM-DD)";
    const geomag::WmmResult w = geomag::wmm_field({*a.lat_deg, *a.lon_deg, alt_m}, *year);
    if (w.status != geomag::WmmStatus::ok) return w.message;
    r.values.field_uT = w.field.f_nT / 1000.0;
    r.values.inclination_rad = w.field.inclination_deg * kRadPerDeg;
    r.source = "WMM-2025 at " + fixed(*a.lat_deg, 4) + " deg, " + fixed(*a.lon_deg, 4) + " deg, " + fixed(alt_m, 0) +
               " m on " + date + "; WGS-84 normal gravity";
  } else if (a.field_uT && a.inclination_deg) {
    r.values.g_mps2 = a.g_mps2.value_or(kStandardGravity_mps2);
    r.values.field_uT = *a.field_uT;
    r.values.inclination_rad = *a.inclination_deg * kRadPerDeg;
    r.source = a.g_mps2 ? "given" : "given field; standard gravity";
  } else {
    r.values.g_mps2 = kStandardGravity_mps2;
    r.source = "standard gravity (no location given)";
  }
  return r;
}

std::string today_utc_date() {
  const auto days = std::chrono::floor<std::chrono::days>(std::chrono::system_clock::now());
  const std::chrono::year_month_day ymd{days};
  std::ostringstream s;
  s << static_cast<int>(ymd.year()) << '-' << std::setw(2) << std::setfill('0') << static_cast<unsigned>(ymd.month())
    << '-' << std::setw(2) << std::setfill('0') << static_cast<unsigned>(ymd.day());
  return s.str();
}

}  // namespace physiod::api
