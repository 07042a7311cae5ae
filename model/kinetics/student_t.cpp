// Student's t upper tail (regularised incomplete beta, continued fraction) and quantile
// (safeguarded Newton on the upper tail).
#include "model/kinetics/student_t.h"

#include <cmath>
#include <numbers>

namespace physiod::kinetics {
namespace {

// log Gamma(x), x > 0, by the Lanczos approximation (g = 7, 9 terms; relative error about
// 1e-15; Lanczos 1964, SIAM J. Numer. Anal. B 1, the coefficients of Godfrey 2001), with
// Gamma(x) = Gamma(x + 1) / x below 1/2. Not std::lgamma: glibc's writes the global
// `signgam`, a data race when two threads fit at once.
double log_gamma(double x) {
  static constexpr double kG = 7.0;
  static constexpr double kC[9] = {0.99999999999980993,  676.5203681218851,     -1259.1392167224028,
                                   771.32342877765313,   -176.61502916214059,   12.507343278686905,
                                   -0.13857109526572012, 9.9843695780195716e-6, 1.5056327351493116e-7};
  if (x < 0.5) return log_gamma(x + 1.0) - std::log(x);
  x -= 1.0;
  double a = kC[0];
  for (int i = 1; i < 9; ++i) a += kC[i] / (x + i);
  const double t = x + kG + 0.5;
  return 0.5 * std::log(2.0 * std::numbers::pi) + (x + 0.5) * std::log(t) - t + std::log(a);
}

// The continued fraction of I_x(a, b) (A&S 26.5.8), evaluated by the modified Lentz
// method; it converges fast for x < (a + 1) / (a + b + 2).
double beta_fraction(double a, double b, double x) {
  constexpr double kTiny = 1e-300;
  constexpr double kEps = 1e-16;
  double c = 1.0;
  double d = 1.0 - (a + b) * x / (a + 1.0);
  if (std::abs(d) < kTiny) d = kTiny;
  d = 1.0 / d;
  double f = d;
  for (int m = 1; m <= 10000; ++m) {
    const double dm = static_cast<double>(m);
    // Even term d_{2m}, then odd term d_{2m+1}.
    for (const double coef : {dm * (b - dm) * x / ((a + 2.0 * dm - 1.0) * (a + 2.0 * dm)),
                              -(a + dm) * (a + b + dm) * x / ((a + 2.0 * dm) * (a + 2.0 * dm + 1.0))}) {
      d = 1.0 + coef * d;
      if (std::abs(d) < kTiny) d = kTiny;
      c = 1.0 + coef / c;
      if (std::abs(c) < kTiny) c = kTiny;
      d = 1.0 / d;
      f *= c * d;
    }
    if (std::abs(c * d - 1.0) < kEps) break;
  }
  return f;
}

// I_x(a, b) with x and 1 - x both given, so that neither is formed by a cancelling
// subtraction (x near 1 is the common case: small t).
double incomplete_beta(double a, double b, double x, double one_minus_x) {
  if (x <= 0.0) return 0.0;
  if (one_minus_x <= 0.0) return 1.0;
  const double log_front = log_gamma(a + b) - log_gamma(a) - log_gamma(b) + a * std::log(x) +
                           b * std::log(one_minus_x);
  if (x < (a + 1.0) / (a + b + 2.0)) return std::exp(log_front) * beta_fraction(a, b, x) / a;
  return 1.0 - std::exp(log_front) * beta_fraction(b, a, one_minus_x) / b;
}

double upper_tail(double t, double df) {  // t >= 0
  const double t2 = t * t;
  const double x = df / (df + t2);
  const double one_minus_x = t2 / (df + t2);
  return 0.5 * incomplete_beta(0.5 * df, 0.5, x, one_minus_x);
}

double density(double t, double df) {
  const double log_c = log_gamma(0.5 * (df + 1.0)) - log_gamma(0.5 * df) - 0.5 * std::log(df * std::numbers::pi);
  return std::exp(log_c - 0.5 * (df + 1.0) * std::log1p(t * t / df));
}

bool valid_df(double df) { return std::isfinite(df) && df > 0.0; }

}  // namespace

std::optional<double> student_t_upper_tail(double t, double df) {
  if (!valid_df(df) || !std::isfinite(t)) return std::nullopt;
  return t >= 0.0 ? upper_tail(t, df) : 1.0 - upper_tail(-t, df);
}

std::optional<double> student_t_quantile(double p, double df) {
  if (!valid_df(df) || !(p > 0.0 && p < 1.0)) return std::nullopt;
  if (p == 0.5) return 0.0;
  if (p < 0.5) {
    const auto q = student_t_quantile(1.0 - p, df);
    return q ? std::optional<double>(-*q) : std::nullopt;
  }
  const double target = 1.0 - p;  // the upper tail wanted, in (0, 0.5)
  double lo = 0.0, hi = 1.0;
  while (upper_tail(hi, df) > target) {
    lo = hi;
    hi *= 2.0;
    if (!std::isfinite(hi)) return std::nullopt;  // beyond the double range (df << 1, p -> 1)
  }
  double t = 0.5 * (lo + hi);
  for (int it = 0; it < 300; ++it) {
    const double f = upper_tail(t, df) - target;  // decreasing in t
    if (f > 0.0) lo = t;
    else hi = t;
    double next = t + f / density(t, df);  // Newton: d(upper)/dt = -density
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    const double step = std::abs(next - t);
    t = next;
    if (step <= 1e-14 * t || hi - lo <= 1e-15 * hi) break;
  }
  return t;
}

}  // namespace physiod::kinetics
