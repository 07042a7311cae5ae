// Student's t distribution: upper tail and quantile, for the confidence and prediction
// intervals of the kinetics fits (estimate +- SE * t(1 - alpha/2, df)).
// Pure: the standard library only, no Boost.Math (model/ depends on Eigen alone).
#pragma once

#include <optional>

namespace physiod::kinetics {

// P(T > t) for T ~ t(df), df > 0 (not necessarily an integer). Through the regularised
// incomplete beta function: P(T > t) = I_x(df/2, 1/2) / 2 with x = df / (df + t^2), t >= 0
// (Abramowitz and Stegun 26.7.1 and 26.5.27); I_x by its continued fraction (A&S 26.5.8).
// nullopt when df is not a positive finite number or t is not finite.
std::optional<double> student_t_upper_tail(double t, double df);

// The p-quantile: the t with P(T <= t) = p, for p in (0, 1) and df > 0. Solved on the
// upper tail (accurate for p near 1) by Newton steps kept inside a bisection bracket;
// relative accuracy about 1e-12. nullopt outside the domain.
std::optional<double> student_t_quantile(double p, double df);

}  // namespace physiod::kinetics
