// The seeded random-number source (see rng.h).
#include "model/common/rng.h"

#include <cmath>
#include <numbers>

namespace physiod {

double Rng::normal() {
  const double a = uniform(), b = uniform();
  return std::sqrt(-2.0 * std::log(a)) * std::cos(2.0 * std::numbers::pi * b);
}

}  // namespace physiod
