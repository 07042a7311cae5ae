// Reproducible random numbers for tests, seeds stated at each use: the model's Rng, and
// a 64-bit variant some older tests were measured with.
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>

#include "model/common/rng.h"

namespace physiod::test {

// The model's seeded source (model/common/rng.h): tests draw from the same generator as
// the simulators they drive.
using Rng = physiod::Rng;

// The 64-bit variant the identification and protocol tests were written with (53-bit
// uniforms, both Box-Muller values used): kept as is so that their seeds keep meaning
// the same records.
class Rng64 {
 public:
  explicit Rng64(std::uint64_t seed) : g_(seed) {}
  double uniform() { return (static_cast<double>(g_() >> 11) + 0.5) * 0x1.0p-53; }  // (0, 1)
  double normal() {
    if (have_) {
      have_ = false;
      return spare_;
    }
    const double r = std::sqrt(-2.0 * std::log(uniform())), a = 2.0 * std::numbers::pi * uniform();
    spare_ = r * std::sin(a);
    have_ = true;
    return r * std::cos(a);
  }
  int integer(int lo, int hi) { return lo + static_cast<int>(uniform() * (hi - lo + 1)); }  // lo..hi

 private:
  std::mt19937_64 g_;
  bool have_ = false;
  double spare_ = 0.0;
};

}  // namespace physiod::test
