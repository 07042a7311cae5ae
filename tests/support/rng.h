// Reproducible random numbers for tests: std::mt19937 with a stated seed (its output
// sequence is fixed by the C++ standard; <random>'s distributions are not, so uniform and
// normal are made here: the same seed gives the same numbers with every standard library).
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>

namespace physiod::test {

class Rng {
 public:
  explicit Rng(std::uint32_t seed) : gen_(seed) {}
  double uniform() { return (static_cast<double>(gen_()) + 0.5) / 4294967296.0; }  // (0, 1)
  double normal() {  // Box-Muller
    const double a = uniform(), b = uniform();
    return std::sqrt(-2.0 * std::log(a)) * std::cos(2.0 * std::numbers::pi * b);
  }

 private:
  std::mt19937 gen_;
};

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
