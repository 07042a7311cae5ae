// The real physio binary: `physio wmm` at an official WMM2025 test point (2025.0, 0 km,
// lat 80, lon 0: X 6521.6, Y 145.9, Z 54791.5 nT, D 1.28 deg, data/wmm/test_values.csv)
// given as --year and as --date 2025-01-01, with WGS-84 normal gravity there (Somigliana,
// TR8350.2: 9.8321849378 m/s^2 at the pole); today's date by default; a date outside the
// model's validity (exit 1, the model's message) and bad usage (exit 2), one line on stderr.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>
#include <vector>

#include "model/geomag/wmm.h"
#include "tests/support/process.h"

namespace physiod::test {
namespace {

using nlohmann::json;

int lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

void expect_official_point(const json& j) {
  EXPECT_EQ(j.at("model"), "WMM-2025");
  EXPECT_EQ(j.at("decimal_year").get<double>(), 2025.0);
  EXPECT_EQ(j.at("lat_deg").get<double>(), 80.0);
  EXPECT_EQ(j.at("lon_deg").get<double>(), 0.0);
  EXPECT_EQ(j.at("alt_m").get<double>(), 0.0);
  const double x = j.at("x_nT"), y = j.at("y_nT"), z = j.at("z_nT");
  EXPECT_LE(std::abs(x - 6521.6), 0.06);
  EXPECT_LE(std::abs(y - 145.9), 0.06);
  EXPECT_LE(std::abs(z - 54791.5), 0.06);
  EXPECT_LE(std::abs(j.at("declination_deg").get<double>() - 1.28), 0.006);
  EXPECT_NEAR(j.at("h_nT").get<double>(), std::hypot(6521.6, 145.9), 0.1);
  EXPECT_NEAR(j.at("f_nT").get<double>(), std::sqrt(6521.6 * 6521.6 + 145.9 * 145.9 + 54791.5 * 54791.5), 0.1);
  EXPECT_NEAR(j.at("inclination_deg").get<double>(),
              std::atan2(54791.5, std::hypot(6521.6, 145.9)) * 180.0 / std::numbers::pi, 2e-4);
  // Somigliana at 80 deg from TR8350.2's equator and pole values, written out here:
  // gamma_e (1 + k s^2) / sqrt(1 - e^2 s^2), k = 0.00193185265241, e^2 = 6.69437999013e-3.
  const double s2 = std::pow(std::sin(80.0 * std::numbers::pi / 180.0), 2);
  EXPECT_NEAR(j.at("g_mps2").get<double>(),
              9.7803253359 * (1 + 0.00193185265241 * s2) / std::sqrt(1 - 6.69437999013e-3 * s2), 1e-9);
  EXPECT_GT(j.at("g_mps2").get<double>(), 9.83);
  EXPECT_LT(j.at("g_mps2").get<double>(), 9.8321849378);
  std::printf("[ measured ] physio wmm 80 N 0 E 2025.0: X %.3f Y %.3f Z %.3f nT, D %.4f I %.4f deg, g %.10f m/s^2\n", x,
              y, z, j.at("declination_deg").get<double>(), j.at("inclination_deg").get<double>(),
              j.at("g_mps2").get<double>());
}

TEST(PhysioWmm, OfficialTestPointByYearAndByDate) {
  const RunResult by_year = run({PHYSIO_BIN, "wmm", "--lat", "80", "--lon", "0", "--alt-m", "0", "--year", "2025.0"});
  ASSERT_EQ(by_year.exit_code, 0) << by_year.err;
  EXPECT_TRUE(by_year.err.empty()) << by_year.err;
  const json y = json::parse(by_year.out);
  EXPECT_TRUE(y.at("date").is_null());
  expect_official_point(y);

  const RunResult by_date = run({PHYSIO_BIN, "wmm", "--lat=80", "--lon=0", "--date=2025-01-01"});
  ASSERT_EQ(by_date.exit_code, 0) << by_date.err;
  const json d = json::parse(by_date.out);
  EXPECT_EQ(d.at("date"), "2025-01-01");
  expect_official_point(d);
}

TEST(PhysioWmm, SouthernHemisphereAtHeight) {
  // Official point 2027.5, 100 km, lat -80, lon 240: X 5984.0, Y 14760.1, Z -49317.7 nT.
  const RunResult r = run({PHYSIO_BIN, "wmm", "--lat", "-80", "--lon", "240", "--alt-m", "100000", "--year", "2027.5"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_LE(std::abs(j.at("x_nT").get<double>() - 5984.0), 0.06);
  EXPECT_LE(std::abs(j.at("y_nT").get<double>() - 14760.1), 0.06);
  EXPECT_LE(std::abs(j.at("z_nT").get<double>() - -49317.7), 0.06);
  EXPECT_LE(std::abs(j.at("declination_deg").get<double>() - 67.93), 0.006);
}

std::string today_utc() {
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  char buf[16];
  std::strftime(buf, sizeof buf, "%Y-%m-%d", &utc);
  return buf;
}

TEST(PhysioWmm, DefaultDateIsToday) {
  const std::string before = today_utc();
  const RunResult r = run({PHYSIO_BIN, "wmm", "--lat", "45", "--lon", "7"});
  const std::string after = today_utc();  // the run may straddle midnight UTC
  if (*geomag::decimal_year_from_iso(before) > geomag::kWmmValidToYear) {
    EXPECT_EQ(r.exit_code, 1) << r.err;  // past WMM2025's validity: its successor is due
    return;
  }
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  const std::string date = j.at("date");
  EXPECT_TRUE(date == before || date == after) << date << " (today " << before << ")";
  EXPECT_EQ(j.at("decimal_year").get<double>(), *geomag::decimal_year_from_iso(date));
  std::printf("[ measured ] physio wmm 45 N 7 E today (%s): F %.1f nT, I %.3f deg, D %.3f deg, g %.6f m/s^2\n",
              date.c_str(), j.at("f_nT").get<double>(), j.at("inclination_deg").get<double>(),
              j.at("declination_deg").get<double>(), j.at("g_mps2").get<double>());
}

TEST(PhysioWmm, DateOutsideValidityIsExit1) {
  const RunResult r = run({PHYSIO_BIN, "wmm", "--lat", "45", "--lon", "7", "--year", "2031.2"});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_EQ(r.err, "physio wmm: date 2031.2 is outside WMM2025's validity 2025 to 2030\n");
  EXPECT_TRUE(r.out.empty());
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"--date", "2024-12-31"}, {"--date", "2030-01-02"}, {"--alt-m", "900000"}}) {
    std::vector<std::string> argv{PHYSIO_BIN, "wmm", "--lat", "45", "--lon", "7"};
    argv.insert(argv.end(), args.begin(), args.end());
    const RunResult bad = run(argv);
    EXPECT_EQ(bad.exit_code, 1) << args.back() << ": " << bad.err;
    EXPECT_EQ(lines(bad.err), 1) << bad.err;
    EXPECT_TRUE(bad.err.starts_with("physio wmm: ")) << bad.err;
  }
}

TEST(PhysioWmm, BadUsageIsExit2) {
  for (const std::vector<std::string>& args : {std::vector<std::string>{},
                                               {"--lon", "7"},
                                               {"--lat", "45"},
                                               {"--lat", "45", "--lon", "7", "--bogus", "1"},
                                               {"--lat", "north", "--lon", "7"},
                                               {"--lat", "45", "--lon", "7e"},
                                               {"--lat", "45", "--lon", "7", "--alt-m"},
                                               {"--lat", "45", "--lon", "7", "--date", "2025-02-30"},
                                               {"--lat", "45", "--lon", "7", "--date", "2025-2-3"},
                                               {"--lat", "45", "--lon", "7", "--year", "nan"},
                                               {"--lat", "45", "--lon", "7", "--year", "2026", "--date", "2026-01-01"},
                                               {"--lat", "45", "--lon", "7", "stray"}}) {
    std::vector<std::string> argv{PHYSIO_BIN, "wmm"};
    argv.insert(argv.end(), args.begin(), args.end());
    const RunResult r = run(argv);
    const std::string what = args.empty() ? "(no arguments)" : args.back();
    EXPECT_EQ(r.exit_code, 2) << what << ": " << r.err;
    EXPECT_EQ(lines(r.err), 1) << what << ": " << r.err;
    EXPECT_TRUE(r.err.starts_with("physio wmm: ")) << r.err;
    EXPECT_TRUE(r.out.empty()) << what;
  }
}

}  // namespace
}  // namespace physiod::test
