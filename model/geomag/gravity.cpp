// WGS-84 normal gravity (NIMA TR8350.2, 3rd edition, chapter 4):
//   on the ellipsoid, Somigliana's closed formula (eq. 4-1)
//     gamma(phi) = gamma_e (1 + k sin^2 phi) / sqrt(1 - e^2 sin^2 phi),
//     k = b gamma_p / (a gamma_e) - 1;
//   above it, the Taylor series in height to second order (eq. 4-3)
//     gamma_h = gamma [1 - 2/a (1 + f + m - 2 f sin^2 phi) h + 3 h^2 / a^2],
//     m = omega^2 a^2 b / GM.
// phi geodetic latitude, h height above the ellipsoid in m, gamma in m/s^2.
#include "model/geomag/gravity.h"

#include <cmath>
#include <numbers>

#include "model/common/units.h"

namespace physiod::geomag {
namespace {

// The WGS-84 constants as TR8350.2 tabulates them (tables 3.1 to 3.3).
constexpr double kA_m = 6378137.0;          // semi-major axis
constexpr double kF = 1.0 / 298.257223563;  // flattening
constexpr double kGammaEquator_mps2 = 9.7803253359;
constexpr double kSomiglianaK = 0.00193185265241;  // k above
constexpr double kE2 = 6.69437999013e-3;           // first eccentricity squared
constexpr double kM = 0.00344978650684;            // omega^2 a^2 b / GM

}  // namespace

double normal_gravity_mps2(double lat_deg, double height_m) {
  const double s = std::sin(lat_deg * kRadPerDeg);
  const double s2 = s * s;
  const double gamma = kGammaEquator_mps2 * (1.0 + kSomiglianaK * s2) / std::sqrt(1.0 - kE2 * s2);
  const double h = height_m;
  return gamma * (1.0 - 2.0 / kA_m * (1.0 + kF + kM - 2.0 * kF * s2) * h + 3.0 * h * h / (kA_m * kA_m));
}

}  // namespace physiod::geomag
