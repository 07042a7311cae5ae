// The one seeded random-number source of the model's simulators (poses, the virtual
// athlete, the ankle), the daemon's simulated devices and the tests: std::mt19937, whose
// output sequence the C++ standard fixes ([rand.predef]: the 10000th value of the default
// seed is 4123659995), with uniform and normal variates made here from its raw output.
// <random>'s distributions are implementation-defined and differ between standard
// libraries, so the same seed gives the same numbers with every compiler only this way.
// Pure: a value type, no global state.
#pragma once

#include <cstdint>
#include <random>

namespace physiod {

class Rng {
 public:
  explicit Rng(std::uint32_t seed) : gen_(seed) {}

  // Uniform on the open interval (0, 1): the 32-bit output centred in its 2^-32 bin, so
  // that log(uniform()) is always finite.
  double uniform() { return (static_cast<double>(gen_()) + 0.5) / 4294967296.0; }
  // Uniform on (lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // Standard normal by Box-Muller (Box and Muller 1958), one value per pair of uniforms:
  // no cached second value, so a copy of the generator repeats exactly.
  double normal();
  // A uniform integer in [0, n) for n >= 1 (Lemire's multiply-shift; its bias, below
  // n / 2^32, is far below anything a simulation here resolves).
  std::uint32_t below(std::uint32_t n) {
    return static_cast<std::uint32_t>((static_cast<std::uint64_t>(gen_()) * n) >> 32);
  }

 private:
  std::mt19937 gen_;
};

}  // namespace physiod
