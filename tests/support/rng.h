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

}  // namespace physiod::test
