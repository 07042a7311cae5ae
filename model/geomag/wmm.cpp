// WMM2025 synthesis, following the model equations of the WMM2025 Technical Report
// (NOAA NCEI and BGS, section 1.2 "Model equations"):
//   1. geodetic (lat, lon, height above WGS-84) to geocentric spherical (lat', lon, r);
//   2. time-adjusted Gauss coefficients g(t) = g + (t - t0) g_dot, h likewise (nT);
//   3. the field in the geocentric frame from the Schmidt semi-normalised associated
//      Legendre functions P_n^m(sin lat') and their derivatives d/dlat', with a = 6371.2 km:
//        X' = -sum_n (a/r)^(n+2) sum_m (g cos m lon + h sin m lon) dP_n^m/dlat'
//        Y' =  1/cos lat' sum_n (a/r)^(n+2) sum_m m (g sin m lon - h cos m lon) P_n^m
//        Z' = -sum_n (n+1) (a/r)^(n+2) sum_m (g cos m lon + h sin m lon) P_n^m
//   4. the rotation by lat' - lat into the geodetic frame (X north, Y east, Z down);
//   5. H, F, I = atan2(Z, H), D = atan2(Y, X).
//
// The Legendre functions come from the standard three-term recursion in degree (e.g.
// Langel 1987, Geomagnetism vol. 1, ch. 4). For m >= 1 every P_n^m carries a factor
// cos^m lat', so the recursion is run on S_n^m = P_n^m / cos lat' instead: Y' then needs
// no division by cos lat', which vanishes at the geographic poles. The official software
// switches to a special summation there; S gives the same limit without a second path.
#include "model/geomag/wmm.h"

#include <array>
#include <cmath>
#include <numbers>
#include <string>
#include <utility>

#include "model/geomag/wmm_coefficients.h"
#include "model/common/units.h"
#include "model/text/number_format.h"

namespace physiod::geomag {
namespace {

// WGS-84 ellipsoid (NIMA TR8350.2): semi-major axis and flattening.
constexpr double kWgs84A_m = 6378137.0;
constexpr double kWgs84F = 1.0 / 298.257223563;
constexpr double kWgs84E2 = kWgs84F * (2.0 - kWgs84F);
// The WMM's geomagnetic reference radius.
constexpr double kReferenceRadius_m = 6371200.0;

constexpr int kN = kWmmMaxDegree + 1;
using Table = std::array<std::array<double, kN>, kN>;  // [n][m]

WmmResult refuse(WmmStatus status, std::string message) {
  WmmResult r;
  r.status = status;
  r.message = std::move(message);
  return r;
}

bool is_leap(int year) { return (year % 4 == 0 && year % 100 != 0) || year % 400 == 0; }

int days_in_month(int year, int month) {
  static constexpr std::array<int, 12> kDays = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  return month == 2 && is_leap(year) ? 29 : kDays[static_cast<std::size_t>(month - 1)];
}

}  // namespace

std::string_view to_string(WmmStatus s) {
  switch (s) {
    case WmmStatus::ok:
      return "ok";
    case WmmStatus::date_out_of_range:
      return "date_out_of_range";
    case WmmStatus::position_out_of_range:
      return "position_out_of_range";
    case WmmStatus::invalid_input:
      return "invalid_input";
  }
  return "unknown";
}

WmmResult wmm_field(const GeodeticPoint& p, double decimal_year) {
  if (!std::isfinite(p.lat_deg) || !std::isfinite(p.lon_deg) || !std::isfinite(p.height_m) ||
      !std::isfinite(decimal_year))
    return refuse(WmmStatus::invalid_input, "latitude " + text::shortest(p.lat_deg) + ", longitude " +
                                                text::shortest(p.lon_deg) + ", height " + text::shortest(p.height_m) +
                                                " m and date " + text::shortest(decimal_year) +
                                                " must all be finite numbers");
  if (decimal_year < kWmmValidFromYear || decimal_year > kWmmValidToYear)
    return refuse(WmmStatus::date_out_of_range,
                  "date " + text::shortest(decimal_year) + " is outside WMM2025's validity " +
                      text::shortest(kWmmValidFromYear) + " to " + text::shortest(kWmmValidToYear));
  if (p.lat_deg < -90.0 || p.lat_deg > 90.0)
    return refuse(WmmStatus::position_out_of_range,
                  "latitude " + text::shortest(p.lat_deg) + " deg is outside -90 to 90 deg");
  if (p.lon_deg < -360.0 || p.lon_deg > 360.0)
    return refuse(WmmStatus::position_out_of_range,
                  "longitude " + text::shortest(p.lon_deg) + " deg is outside -360 to 360 deg");
  if (p.height_m < kWmmMinHeightM || p.height_m > kWmmMaxHeightM)
    return refuse(WmmStatus::position_out_of_range,
                  "height " + text::shortest(p.height_m) + " m above the ellipsoid is outside WMM2025's validity " +
                      text::shortest(kWmmMinHeightM / 1000.0) + " to " + text::shortest(kWmmMaxHeightM / 1000.0) + " km");

  // 1. Geodetic to geocentric spherical: the point in its meridian plane (xy_m, z_m),
  // from the prime-vertical radius of curvature rc.
  const double lat = p.lat_deg * kRadPerDeg, lon = p.lon_deg * kRadPerDeg;
  const double sin_lat = std::sin(lat), cos_lat = std::cos(lat);
  const double rc = kWgs84A_m / std::sqrt(1.0 - kWgs84E2 * sin_lat * sin_lat);
  const double xy_m = (rc + p.height_m) * cos_lat;
  const double z_m = (rc * (1.0 - kWgs84E2) + p.height_m) * sin_lat;
  const double r_m = std::hypot(xy_m, z_m);
  const double t = z_m / r_m;   // sin lat'
  const double u = xy_m / r_m;  // cos lat' (>= 0)

  // 3a. Legendre functions: P (m = 0), S = P / u (m >= 1), and dP/dlat' (all m), using
  // dt/dlat' = u and du/dlat' = -t.
  Table P{}, S{}, dP{};
  P[0][0] = 1.0;
  for (int n = 1; n < kN; ++n) {
    const double dn = n;
    // m = 0: P_n = ((2n-1) t P_{n-1} - (n-1) P_{n-2}) / n.
    const double p2 = n >= 2 ? P[n - 2][0] : 0.0, dp2 = n >= 2 ? dP[n - 2][0] : 0.0;
    P[n][0] = ((2.0 * dn - 1.0) * t * P[n - 1][0] - (dn - 1.0) * p2) / dn;
    dP[n][0] = ((2.0 * dn - 1.0) * (u * P[n - 1][0] + t * dP[n - 1][0]) - (dn - 1.0) * dp2) / dn;
    // Sectoral m = n: P_1^1 = u; P_n^n = sqrt((2n-1)/(2n)) u P_{n-1}^{n-1} for n >= 2.
    if (n == 1) {
      S[1][1] = 1.0;
      dP[1][1] = -t;
    } else {
      const double c = std::sqrt((2.0 * dn - 1.0) / (2.0 * dn));
      const double p_prev = u * S[n - 1][n - 1];
      S[n][n] = c * u * S[n - 1][n - 1];
      dP[n][n] = c * (-t * p_prev + u * dP[n - 1][n - 1]);
    }
    // 1 <= m < n: P_n^m = ((2n-1) t P_{n-1}^m - sqrt((n-1)^2 - m^2) P_{n-2}^m) / sqrt(n^2 - m^2),
    // with P_{m-1}^m = 0. Linear in P, so S obeys it too.
    for (int m = 1; m < n; ++m) {
      const double dm = m;
      const double k = std::sqrt((dn - 1.0) * (dn - 1.0) - dm * dm);
      const double inv = 1.0 / std::sqrt(dn * dn - dm * dm);
      const double s2 = n - 2 >= m ? S[n - 2][m] : 0.0, dp2m = n - 2 >= m ? dP[n - 2][m] : 0.0;
      S[n][m] = ((2.0 * dn - 1.0) * t * S[n - 1][m] - k * s2) * inv;
      dP[n][m] = ((2.0 * dn - 1.0) * (u * u * S[n - 1][m] + t * dP[n - 1][m]) - k * dp2m) * inv;
    }
  }

  // 2 and 3b. Time-adjusted coefficients, summed.
  const WmmCoefficientSet set = wmm2025_coefficients();
  const double dt_yr = decimal_year - set.epoch_year;
  std::array<double, kN> cos_m{}, sin_m{};
  for (int m = 0; m < kN; ++m) cos_m[m] = std::cos(m * lon), sin_m[m] = std::sin(m * lon);
  const double ratio = kReferenceRadius_m / r_m;
  std::array<double, kN> ratio_pow{};  // (a/r)^(n+2)
  ratio_pow[0] = ratio * ratio;
  for (int n = 1; n < kN; ++n) ratio_pow[n] = ratio_pow[n - 1] * ratio;

  double x_nT = 0.0, y_nT = 0.0, z_nT = 0.0;  // geocentric X', Y', Z'
  for (const WmmCoefficient& c : set.coefficients) {
    const double g = c.g_nT + dt_yr * c.g_dot_nT_per_yr;
    const double h = c.h_nT + dt_yr * c.h_dot_nT_per_yr;
    const double w = ratio_pow[c.n];
    const double cos_term = g * cos_m[c.m] + h * sin_m[c.m];
    const double p_nm = c.m == 0 ? P[c.n][0] : u * S[c.n][c.m];
    x_nT -= w * cos_term * dP[c.n][c.m];
    z_nT -= (c.n + 1.0) * w * cos_term * p_nm;
    if (c.m > 0) y_nT += w * c.m * (g * sin_m[c.m] - h * cos_m[c.m]) * S[c.n][c.m];
  }

  // 4. Geocentric to geodetic: a rotation about the east axis by psi = lat' - lat.
  const double psi = std::atan2(t, u) - lat;
  const double cos_psi = std::cos(psi), sin_psi = std::sin(psi);
  WmmResult r;
  FieldElements& f = r.field;
  f.x_nT = x_nT * cos_psi - z_nT * sin_psi;
  f.y_nT = y_nT;
  f.z_nT = x_nT * sin_psi + z_nT * cos_psi;

  // 5. The other elements.
  f.h_nT = std::hypot(f.x_nT, f.y_nT);
  f.f_nT = std::hypot(f.h_nT, f.z_nT);
  f.inclination_deg = std::atan2(f.z_nT, f.h_nT) * kDegPerRad;
  f.declination_deg = std::atan2(f.y_nT, f.x_nT) * kDegPerRad;
  return r;
}

std::optional<double> decimal_year(int year, int month, int day) {
  if (year < 1 || year > 9999 || month < 1 || month > 12 || day < 1 || day > days_in_month(year, month))
    return std::nullopt;
  int day_of_year = day;
  for (int m = 1; m < month; ++m) day_of_year += days_in_month(year, m);
  const double days_in_year = is_leap(year) ? 366.0 : 365.0;
  return year + (day_of_year - 1) / days_in_year;
}

std::optional<double> decimal_year_from_iso(std::string_view s) {
  if (s.size() != 10 || s[4] != '-' || s[7] != '-') return std::nullopt;
  const auto field = [&](std::size_t from, std::size_t len) -> std::optional<int> {
    int v = 0;
    for (std::size_t i = from; i < from + len; ++i) {
      if (s[i] < '0' || s[i] > '9') return std::nullopt;
      v = 10 * v + (s[i] - '0');
    }
    return v;
  };
  const auto y = field(0, 4), m = field(5, 2), d = field(8, 2);
  if (!y || !m || !d) return std::nullopt;
  return decimal_year(*y, *m, *d);
}

}  // namespace physiod::geomag
