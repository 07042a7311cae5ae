// The World Magnetic Model 2025 (NOAA NCEI and BGS): the main geomagnetic field at a
// place and date, for the magnetometer calibration's reference |M_ref| and dip I
// (METHOD.md section 1). The synthesis and the calendar helpers; the coefficients are
// compiled in (model/geomag/wmm_coefficients.h).
//
// Units: latitude and longitude in degrees (geodetic, WGS-84), height in metres above the
// WGS-84 ellipsoid (not above sea level: the geoid departs from the ellipsoid by up to
// about 100 m, and the field's vertical gradient of about 0.025 nT/m makes that up to
// 2.5 nT, 0.005 % of F), the date as a decimal year, the field in nT,
// the angles in degrees. Frame: X north, Y east, Z down (geodetic). Inclination I is
// positive when the field points below the horizontal; declination D is positive east
// of true north.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace physiod::geomag {

// The validity the WMM2025 Technical Report states: the five years from the epoch, and
// heights from 1 km below to 850 km above the ellipsoid.
inline constexpr double kWmmValidFromYear = 2025.0;
inline constexpr double kWmmValidToYear = 2030.0;
inline constexpr double kWmmMinHeightM = -1000.0;
inline constexpr double kWmmMaxHeightM = 850000.0;

struct GeodeticPoint {
  double lat_deg = 0.0;   // [-90, 90]
  double lon_deg = 0.0;   // [-360, 360]: east positive, 240 is the same as -120
  double height_m = 0.0;  // above the WGS-84 ellipsoid, [-1000, 850000]
};

struct FieldElements {
  double x_nT = 0.0;             // north
  double y_nT = 0.0;             // east
  double z_nT = 0.0;             // down
  double h_nT = 0.0;             // horizontal intensity sqrt(X^2 + Y^2)
  double f_nT = 0.0;             // total intensity sqrt(X^2 + Y^2 + Z^2)
  double inclination_deg = 0.0;  // atan2(Z, H)
  double declination_deg = 0.0;  // atan2(Y, X)
};

enum class WmmStatus {
  ok,
  date_out_of_range,      // outside [kWmmValidFromYear, kWmmValidToYear]
  position_out_of_range,  // latitude, longitude or height outside the ranges above
  invalid_input,          // NaN or infinite
};
std::string_view to_string(WmmStatus s);

struct WmmResult {
  WmmStatus status = WmmStatus::ok;
  std::string message;  // empty when ok
  FieldElements field;  // zero unless ok
};

// The WMM2025 main field at p on decimal_year. At the geographic poles (lat = +-90) X and
// Y are taken along the meridian lon_deg (X points along it towards the pole), so they
// turn with lon_deg while H, Z, F and I do not.
WmmResult wmm_field(const GeodeticPoint& p, double decimal_year);

// The WMM software's decimal year of a Gregorian calendar date:
// year + (day_of_year - 1) / days_in_year (365 or 366), so 1 January is exactly the year.
// nullopt for a date that does not exist (month 13, 2025-02-29) or a year outside 1..9999.
std::optional<double> decimal_year(int year, int month, int day);

// The same from exactly "YYYY-MM-DD" (four, two and two digits, nothing around them).
std::optional<double> decimal_year_from_iso(std::string_view yyyy_mm_dd);

}  // namespace physiod::geomag
