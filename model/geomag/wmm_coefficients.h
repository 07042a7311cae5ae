// The Gauss coefficients of the World Magnetic Model 2025 (NOAA NCEI and BGS, public
// domain), compiled in: model/CMakeLists.txt turns model/geomag/WMM2025.COF into a
// constant table at configure time, so the model reads no file at run time.
//
// Units: g, h in nT (Schmidt semi-normalised, reference radius 6371.2 km) at the epoch;
// the secular variation g_dot, h_dot in nT per year.
#pragma once

#include <cstddef>
#include <span>
#include <string_view>

namespace physiod::geomag {

inline constexpr int kWmmMaxDegree = 12;
// n = 1..12, m = 0..n: 12 * 15 / 2 rows.
inline constexpr std::size_t kWmmCoefficientCount = kWmmMaxDegree * (kWmmMaxDegree + 3) / 2;

struct WmmCoefficient {
  int n, m;
  double g_nT, h_nT, g_dot_nT_per_yr, h_dot_nT_per_yr;
};

struct WmmCoefficientSet {
  std::string_view model_name;                   // "WMM-2025", as the file's header states it
  std::string_view release_date;                 // "11/13/2024" (MM/DD/YYYY), as the header states it
  double epoch_year;                             // 2025.0
  std::span<const WmmCoefficient> coefficients;  // in the order n = 1..12, m = 0..n
};

WmmCoefficientSet wmm2025_coefficients();

}  // namespace physiod::geomag
