// World Magnetic Model 2025 and WGS-84 normal gravity (model/geomag/):
// - the compiled-in coefficient table equals the published WMM2025.COF row by row;
// - the 12 official WMM2025 test values (data/wmm/test_values.csv) reproduced: X, Y, Z
//   within 0.06 nT and D within 0.006 deg of the values published to 0.1 nT and 0.01 deg,
//   H, F and I consistent with the published X, Y, Z;
// - the geographic poles: finite, continuous with a point 1 m away, and the same physical
//   horizontal vector whatever meridian the frame is taken along;
// - every refusal (date, latitude, longitude, height, NaN / infinity) and its message;
// - decimal years (the WMM software's convention) and strict YYYY-MM-DD parsing;
// - normal gravity against TR8350.2's published equator and pole values, Somigliana
//   evaluated in long double, and the exact closed-form normal gravity above the
//   ellipsoid (ellipsoidal coordinates, TR8350.2 section 4.2) in long double.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "model/geomag/gravity.h"
#include "model/geomag/wmm.h"
#include "model/geomag/wmm_coefficients.h"
#include "tests/support/test_data.h"

namespace physiod::geomag {
namespace {


// ---------------------------------------------------------------------------------------
// Coefficients.

// The published file is the one the product ships (model/geomag/, NOAA's text unchanged:
// tests/data/wmm/README.md gives its SHA-256), from which CMake generates the table.
const std::string kCofPath = std::string(PHYSIOD_SOURCE_DIR) + "/model/geomag/WMM2025.COF";

TEST(WmmCoefficients, TableIsThePublishedFile) {
  std::ifstream f(kCofPath);
  ASSERT_TRUE(f) << "missing " << kCofPath;
  double epoch = 0.0;
  std::string name, date;
  f >> epoch >> name >> date;
  const WmmCoefficientSet set = wmm2025_coefficients();
  EXPECT_EQ(set.epoch_year, epoch);
  EXPECT_EQ(set.model_name, name);
  EXPECT_EQ(set.release_date, date);
  EXPECT_EQ(set.epoch_year, kWmmValidFromYear);
  EXPECT_EQ(set.epoch_year + 5.0, kWmmValidToYear);
  ASSERT_EQ(set.coefficients.size(), kWmmCoefficientCount);
  std::string line;
  std::getline(f, line);
  std::size_t i = 0;
  while (std::getline(f, line) && line.find("9999") == std::string::npos) {
    std::istringstream row(line);
    int n = 0, m = 0;
    double g = 0, h = 0, gd = 0, hd = 0;
    ASSERT_TRUE(row >> n >> m >> g >> h >> gd >> hd) << line;
    ASSERT_LT(i, set.coefficients.size());
    const WmmCoefficient& c = set.coefficients[i++];
    EXPECT_EQ(c.n, n) << line;
    EXPECT_EQ(c.m, m) << line;
    EXPECT_EQ(c.g_nT, g) << line;
    EXPECT_EQ(c.h_nT, h) << line;
    EXPECT_EQ(c.g_dot_nT_per_yr, gd) << line;
    EXPECT_EQ(c.h_dot_nT_per_yr, hd) << line;
  }
  EXPECT_EQ(i, kWmmCoefficientCount);
}

// ---------------------------------------------------------------------------------------
// The official test values.

struct TestValue {
  double year, height_km, lat_deg, lon_deg, x_nT, y_nT, z_nT, decl_deg;
};

std::vector<TestValue> read_test_values() {
  std::ifstream f(test::test_data_path("wmm/test_values.csv"));
  std::vector<TestValue> v;
  std::string line;
  std::getline(f, line);  // header
  while (std::getline(f, line)) {
    if (line.empty()) continue;
    for (char& c : line)
      if (c == ',') c = ' ';
    std::istringstream row(line);
    TestValue t{};
    if (row >> t.year >> t.height_km >> t.lat_deg >> t.lon_deg >> t.x_nT >> t.y_nT >> t.z_nT >> t.decl_deg)
      v.push_back(t);
  }
  return v;
}

TEST(Wmm, OfficialTestValues) {
  const std::vector<TestValue> values = read_test_values();
  ASSERT_EQ(values.size(), 12u) << "tests/data/wmm/test_values.csv";
  double worst_xyz = 0.0, worst_d = 0.0, worst_hf = 0.0, worst_i = 0.0;
  for (const TestValue& t : values) {
    SCOPED_TRACE(testing::Message() << t.year << " " << t.height_km << " km " << t.lat_deg << " " << t.lon_deg);
    const WmmResult r = wmm_field({t.lat_deg, t.lon_deg, t.height_km * 1000.0}, t.year);
    ASSERT_EQ(r.status, WmmStatus::ok) << r.message;
    const FieldElements& f = r.field;
    std::printf(
        "[ measured ] %6.1f %5.1f km %6.1f %6.1f: X %9.3f (%7.1f) Y %9.3f (%7.1f) Z %10.3f (%8.1f) D %7.4f (%6.2f)\n",
        t.year, t.height_km, t.lat_deg, t.lon_deg, f.x_nT, t.x_nT, f.y_nT, t.y_nT, f.z_nT, t.z_nT, f.declination_deg,
        t.decl_deg);
    EXPECT_LE(std::abs(f.x_nT - t.x_nT), 0.06);
    EXPECT_LE(std::abs(f.y_nT - t.y_nT), 0.06);
    EXPECT_LE(std::abs(f.z_nT - t.z_nT), 0.06);
    EXPECT_LE(std::abs(f.declination_deg - t.decl_deg), 0.006);
    worst_xyz = std::max({worst_xyz, std::abs(f.x_nT - t.x_nT), std::abs(f.y_nT - t.y_nT), std::abs(f.z_nT - t.z_nT)});
    worst_d = std::max(worst_d, std::abs(f.declination_deg - t.decl_deg));

    // H, F, I from the published X, Y, Z (rounded to 0.05 nT per component, so F and H
    // move by at most 0.05 sqrt(3) nT and I by that over F).
    const double h = std::hypot(t.x_nT, t.y_nT), F = std::hypot(h, t.z_nT);
    const double inc = std::atan2(t.z_nT, h) * 180.0 / std::numbers::pi;
    EXPECT_LE(std::abs(f.h_nT - h), 0.1);
    EXPECT_LE(std::abs(f.f_nT - F), 0.1);
    EXPECT_LE(std::abs(f.inclination_deg - inc), 2e-4);
    worst_hf = std::max({worst_hf, std::abs(f.h_nT - h), std::abs(f.f_nT - F)});
    worst_i = std::max(worst_i, std::abs(f.inclination_deg - inc));
  }
  std::printf(
      "[ measured ] worst |X,Y,Z - published| %.4f nT, |D - published| %.5f deg, |H,F - from published| %.4f nT, "
      "|I - from published| %.2e deg\n",
      worst_xyz, worst_d, worst_hf, worst_i);
}

// ---------------------------------------------------------------------------------------
// The geographic poles.

// The horizontal field as an Earth-fixed vector (x towards lon 0, y towards lon 90) at a
// pole, from X (along the meridian lon, towards the pole) and Y (east).
std::pair<double, double> horizontal_at_pole(const FieldElements& f, double lat_deg, double lon_deg) {
  const double c = std::cos(lon_deg * std::numbers::pi / 180.0), s = std::sin(lon_deg * std::numbers::pi / 180.0);
  // North at the north pole along meridian lon points to -(c, s); at the south pole to +(c, s).
  const double north = lat_deg > 0.0 ? -1.0 : 1.0;
  return {north * c * f.x_nT - s * f.y_nT, north * s * f.x_nT + c * f.y_nT};
}

TEST(Wmm, GeographicPolesAreFiniteAndFrameConsistent) {
  for (const double lat : {90.0, -90.0}) {
    SCOPED_TRACE(lat);
    const WmmResult ref = wmm_field({lat, 0.0, 0.0}, 2026.0);
    ASSERT_EQ(ref.status, WmmStatus::ok) << ref.message;
    const auto [bx, by] = horizontal_at_pole(ref.field, lat, 0.0);
    for (const double lon : {-170.0, -45.0, 0.0, 37.0, 90.0, 240.0}) {
      SCOPED_TRACE(lon);
      const WmmResult r = wmm_field({lat, lon, 0.0}, 2026.0);
      ASSERT_EQ(r.status, WmmStatus::ok);
      const FieldElements& f = r.field;
      for (const double v : {f.x_nT, f.y_nT, f.z_nT, f.h_nT, f.f_nT, f.inclination_deg, f.declination_deg})
        EXPECT_TRUE(std::isfinite(v));
      const auto [x, y] = horizontal_at_pole(f, lat, lon);
      EXPECT_NEAR(x, bx, 1e-6);
      EXPECT_NEAR(y, by, 1e-6);
      EXPECT_NEAR(f.z_nT, ref.field.z_nT, 1e-6);
      EXPECT_NEAR(f.h_nT, ref.field.h_nT, 1e-6);
      // Continuity: 1e-5 deg (about 1 m) from the pole along the same meridian.
      const double near_lat = lat > 0 ? lat - 1e-5 : lat + 1e-5;
      const WmmResult n = wmm_field({near_lat, lon, 0.0}, 2026.0);
      ASSERT_EQ(n.status, WmmStatus::ok);
      EXPECT_NEAR(n.field.x_nT, f.x_nT, 0.05);
      EXPECT_NEAR(n.field.y_nT, f.y_nT, 0.05);
      EXPECT_NEAR(n.field.z_nT, f.z_nT, 0.05);
    }
    std::printf("[ measured ] pole %+.0f, 2026.0: H %.3f Z %.3f F %.3f nT, I %.4f deg, D at lon 0 %.4f deg\n", lat,
                ref.field.h_nT, ref.field.z_nT, ref.field.f_nT, ref.field.inclination_deg, ref.field.declination_deg);
  }
}

// ---------------------------------------------------------------------------------------
// Refusals.

TEST(Wmm, DateOutsideValidityIsRefused) {
  const WmmResult r = wmm_field({45.0, 7.0, 0.0}, 2031.2);
  EXPECT_EQ(r.status, WmmStatus::date_out_of_range);
  EXPECT_EQ(r.message, "date 2031.2 is outside WMM2025's validity 2025 to 2030");
  EXPECT_EQ(r.field.f_nT, 0.0);
  for (const double year : {2024.999, 2030.001, 2020.0, 1e9, -1e9}) {
    SCOPED_TRACE(year);
    EXPECT_EQ(wmm_field({45.0, 7.0, 0.0}, year).status, WmmStatus::date_out_of_range);
  }
  for (const double year : {2025.0, 2027.0, 2030.0}) {
    SCOPED_TRACE(year);
    EXPECT_EQ(wmm_field({45.0, 7.0, 0.0}, year).status, WmmStatus::ok);
  }
  std::printf("[ measured ] %s\n", r.message.c_str());
}

TEST(Wmm, PositionOutsideValidityIsRefused) {
  const struct {
    GeodeticPoint p;
    WmmStatus status;
    const char* needle;
  } cases[] = {
      {{90.0001, 0.0, 0.0}, WmmStatus::position_out_of_range, "latitude 90.0001 deg"},
      {{-91.0, 0.0, 0.0}, WmmStatus::position_out_of_range, "latitude -91 deg"},
      {{0.0, 360.5, 0.0}, WmmStatus::position_out_of_range, "longitude 360.5 deg"},
      {{0.0, -400.0, 0.0}, WmmStatus::position_out_of_range, "longitude -400 deg"},
      {{0.0, 0.0, -1001.0}, WmmStatus::position_out_of_range, "height -1001 m"},
      {{0.0, 0.0, 850001.0}, WmmStatus::position_out_of_range, "-1 to 850 km"},
      {{std::nan(""), 0.0, 0.0}, WmmStatus::invalid_input, "finite"},
      {{0.0, std::numeric_limits<double>::infinity(), 0.0}, WmmStatus::invalid_input, "longitude inf"},
      {{0.0, 0.0, -std::numeric_limits<double>::infinity()}, WmmStatus::invalid_input, "finite"},
      {{0.0, 0.0, std::nan("")}, WmmStatus::invalid_input, "finite"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.needle);
    const WmmResult r = wmm_field(c.p, 2026.0);
    EXPECT_EQ(r.status, c.status) << to_string(r.status);
    EXPECT_NE(r.message.find(c.needle), std::string::npos) << r.message;
    EXPECT_EQ(r.field.f_nT, 0.0);
  }
  EXPECT_EQ(wmm_field({0.0, 0.0, 0.0}, std::nan("")).status, WmmStatus::invalid_input);
  for (const GeodeticPoint& p :
       {GeodeticPoint{90.0, 0.0, -1000.0}, GeodeticPoint{-90.0, -360.0, 850000.0}, GeodeticPoint{0.0, 360.0, 0.0}}) {
    EXPECT_EQ(wmm_field(p, 2026.0).status, WmmStatus::ok);
  }
}

// ---------------------------------------------------------------------------------------
// Calendar.

TEST(WmmDecimalYear, CalendarDates) {
  EXPECT_EQ(decimal_year(2025, 1, 1), 2025.0);
  EXPECT_EQ(decimal_year_from_iso("2025-01-01"), 2025.0);
  EXPECT_EQ(decimal_year_from_iso("2025-12-31"), 2025.0 + 364.0 / 365.0);
  EXPECT_EQ(decimal_year_from_iso("2028-12-31"), 2028.0 + 365.0 / 366.0);  // leap year: day 366
  EXPECT_EQ(decimal_year_from_iso("2028-02-29"), 2028.0 + 59.0 / 366.0);
  EXPECT_EQ(decimal_year_from_iso("2028-03-01"), 2028.0 + 60.0 / 366.0);
  EXPECT_EQ(decimal_year_from_iso("2025-03-01"), 2025.0 + 59.0 / 365.0);
  EXPECT_EQ(decimal_year_from_iso("2027-07-02"), 2027.0 + 182.0 / 365.0);
  EXPECT_EQ(decimal_year_from_iso("2000-02-29"), 2000.0 + 59.0 / 366.0);  // divisible by 400
  EXPECT_EQ(decimal_year_from_iso("2030-01-01"), 2030.0);
}

TEST(WmmDecimalYear, BadDatesAreRefused) {
  for (const char* bad :
       {"2025-02-29",       "2025-02-30", "1900-02-29", "2025-04-31", "2025-13-01", "2025-00-10",  "2025-01-00",
        "2025-01-32",       "0000-01-01", "2025-1-01",  "2025-01-1",  "2025/01/01", " 2025-01-01", "2025-01-01 ",
        "2025-01-01T00:00", "+025-01-01", "20250101",   "",           "2025-0a-01", "2025--1-01",  "2025-01-+1"}) {
    SCOPED_TRACE(bad);
    EXPECT_FALSE(decimal_year_from_iso(bad));
  }
  EXPECT_FALSE(decimal_year(2025, 2, 29));
  EXPECT_FALSE(decimal_year(2025, 0, 1));
  EXPECT_FALSE(decimal_year(10000, 1, 1));
  EXPECT_FALSE(decimal_year(2025, 6, -1));
}

// ---------------------------------------------------------------------------------------
// Normal gravity.

// WGS-84 defining and derived constants (NIMA TR8350.2 chapter 3).
constexpr long double kA = 6378137.0L, kInvF = 298.257223563L, kGM = 3986004.418e8L, kOmega = 7292115.0e-11L;
constexpr long double kGammaE = 9.7803253359L, kGammaP = 9.8321849378L;

long double somigliana(long double lat_deg) {
  const long double f = 1.0L / kInvF, b = kA * (1.0L - f), e2 = f * (2.0L - f);
  const long double k = b * kGammaP / (kA * kGammaE) - 1.0L;
  const long double s = std::sin(lat_deg * std::numbers::pi_v<long double> / 180.0L);
  return kGammaE * (1.0L + k * s * s) / std::sqrt(1.0L - e2 * s * s);
}

// The exact normal gravity of the level ellipsoid at any point outside it, from
// ellipsoidal-harmonic coordinates (u, beta) (TR8350.2 section 4.2, after Heiskanen and
// Moritz 1967, Physical Geodesy, ch. 2): |(gamma_u, gamma_beta)|. On the ellipsoid
// (u = b) gamma_beta vanishes and gamma_u is Somigliana's formula, which the test checks.
long double exact_normal_gravity(long double lat_deg, long double h_m) {
  const long double f = 1.0L / kInvF, b = kA * (1.0L - f), e2 = f * (2.0L - f);
  const long double E = std::sqrt(kA * kA - b * b);
  const long double lat = lat_deg * std::numbers::pi_v<long double> / 180.0L;
  const long double N = kA / std::sqrt(1.0L - e2 * std::sin(lat) * std::sin(lat));
  const long double rho = (N + h_m) * std::cos(lat), z = (N * (1.0L - e2) + h_m) * std::sin(lat);
  const long double d = rho * rho + z * z - E * E;
  const long double u2 = 0.5L * d * (1.0L + std::sqrt(1.0L + 4.0L * E * E * z * z / (d * d)));
  const long double u = std::sqrt(u2);
  const long double beta = std::atan2(z * std::sqrt(u2 + E * E), u * rho);
  const long double sb = std::sin(beta), cb = std::cos(beta);
  const long double w = std::sqrt((u2 + E * E * sb * sb) / (u2 + E * E));
  const long double q = 0.5L * ((1.0L + 3.0L * u2 / (E * E)) * std::atan(E / u) - 3.0L * u / E);
  const long double q0 = 0.5L * ((1.0L + 3.0L * b * b / (E * E)) * std::atan(E / b) - 3.0L * b / E);
  const long double q_prime = 3.0L * (1.0L + u2 / (E * E)) * (1.0L - u / E * std::atan(E / u)) - 1.0L;
  const long double w2 = kOmega * kOmega;
  const long double gamma_u =
      -(kGM / (u2 + E * E) + w2 * kA * kA * E / (u2 + E * E) * (q_prime / q0) * (0.5L * sb * sb - 1.0L / 6.0L) -
        w2 * u * cb * cb) /
      w;
  const long double gamma_beta =
      (-w2 * kA * kA / std::sqrt(u2 + E * E) * (q / q0) + w2 * std::sqrt(u2 + E * E)) * sb * cb / w;
  return std::hypot(gamma_u, gamma_beta);
}

TEST(NormalGravity, EquatorPolesAndSomigliana) {
  EXPECT_NEAR(normal_gravity_mps2(0.0, 0.0), 9.7803253359, 1e-10);
  EXPECT_NEAR(normal_gravity_mps2(90.0, 0.0), 9.8321849378, 1e-9);  // TR8350.2 chapter 3
  EXPECT_NEAR(normal_gravity_mps2(-90.0, 0.0), 9.8321849378, 1e-9);
  double worst = 0.0;
  for (double lat = -90.0; lat <= 90.0; lat += 7.5) {
    const double d = std::abs(normal_gravity_mps2(lat, 0.0) - static_cast<double>(somigliana(lat)));
    EXPECT_LE(d, 1e-9) << lat;
    worst = std::max(worst, d);
  }
  std::printf("[ measured ] 45 deg: %.10f m/s^2 (Somigliana in long double %.10Lf), worst over -90..90: %.2e\n",
              normal_gravity_mps2(45.0, 0.0), somigliana(45.0L), worst);
}

TEST(NormalGravity, AboveTheEllipsoidMatchesTheExactFormula) {
  // The exact formula's own check: on the ellipsoid it is Somigliana's.
  for (const long double lat : {0.0L, 30.0L, 45.0L, 60.0L, 90.0L})
    EXPECT_NEAR(static_cast<double>(exact_normal_gravity(lat, 0.0L)), static_cast<double>(somigliana(lat)), 1e-9)
        << static_cast<double>(lat);
  // Eq. 4-3 keeps the first-order height term to first order in f and m, and the h^2
  // term: what it leaves out is of order (f + m)^2 2|h|/a gamma and |h|^3/a^3 gamma.
  const double f = 1.0 / 298.257223563, m = 0.00344978650684, a = 6378137.0;
  double worst_3km = 0.0, worst_20km = 0.0;
  for (const double lat : {-80.0, -45.0, 0.0, 20.0, 45.0, 67.5, 90.0}) {
    for (const double h : {-1000.0, 500.0, 1000.0, 3000.0, 9000.0, 20000.0}) {
      SCOPED_TRACE(testing::Message() << lat << " deg " << h << " m");
      const double g = normal_gravity_mps2(lat, h);
      const double d = std::abs(g - static_cast<double>(exact_normal_gravity(lat, h)));
      const double bound = ((f + m) * (f + m) * 2.0 * std::abs(h) / a + std::pow(std::abs(h) / a, 3)) * g;
      EXPECT_LE(d, bound);
      if (std::abs(h) <= 3000.0) worst_3km = std::max(worst_3km, d);
      worst_20km = std::max(worst_20km, d);
    }
  }
  // The free-air gradient: 1 km up takes about 3.086e-3 m/s^2 off (0.3086 mGal/m).
  const double drop_45 = normal_gravity_mps2(45.0, 0.0) - normal_gravity_mps2(45.0, 1000.0);
  for (const double lat : {0.0, 45.0, 90.0})
    EXPECT_NEAR(normal_gravity_mps2(lat, 0.0) - normal_gravity_mps2(lat, 1000.0), 3.086e-3, 5e-6) << lat;
  std::printf(
      "[ measured ] 45 deg, 1000 m: %.10f m/s^2 (exact %.10Lf); 1 km drop %.4e m/s^2 (equator %.4e, pole %.4e); "
      "worst |series - exact| %.2e (|h| <= 3 km), %.2e (<= 20 km)\n",
      normal_gravity_mps2(45.0, 1000.0), exact_normal_gravity(45.0L, 1000.0L), drop_45,
      normal_gravity_mps2(0.0, 0.0) - normal_gravity_mps2(0.0, 1000.0),
      normal_gravity_mps2(90.0, 0.0) - normal_gravity_mps2(90.0, 1000.0), worst_3km, worst_20km);
}

}  // namespace
}  // namespace physiod::geomag
