// Ellipsoid fit: algebraic quadric start and Levenberg-Marquardt refinement (see the header).
#include "model/calibration/ellipsoid_fit.h"

#include <cmath>
#include <vector>

#include "model/calibration/magnitude_calibration.h"
#include "model/calibration/quality.h"
#include "model/text/number_format.h"

namespace physiod::calibration {
namespace {

Eigen::Matrix3d symmetric_of(const Eigen::VectorXd& x) {
  Eigen::Matrix3d g;
  g << x(0), x(3), x(4), x(3), x(1), x(5), x(4), x(5), x(2);
  return g;
}

}  // namespace

EllipsoidFit fit_ellipsoid(std::span<const Eigen::Vector3d> raw, double reference_magnitude, Sensor sensor,
                           const EllipsoidOptions& options) {
  if (!std::isfinite(reference_magnitude) || !(reference_magnitude > 0.0))
    return refusal<EllipsoidFit>(Status::invalid_input, "the reference magnitude must be positive and finite (is " +
                                             text::significant(reference_magnitude) + ")");
  for (std::size_t i = 0; i < raw.size(); ++i)
    if (!raw[i].allFinite())
      return refusal<EllipsoidFit>(Status::invalid_input, "observation " + std::to_string(i) + " is not finite (NaN or infinite)");
  const int needed = minimum_observations(Method::ellipsoid9);
  if (static_cast<int>(raw.size()) < needed)
    return refusal<EllipsoidFit>(Status::too_few_observations,
                  std::to_string(raw.size()) + " poses given, ellipsoid9 needs at least " + std::to_string(needed));

  const auto n = static_cast<Eigen::Index>(raw.size());
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& v : raw) mean += v;
  mean /= static_cast<double>(n);
  double ss = 0.0;
  for (const Eigen::Vector3d& v : raw) ss += (v - mean).squaredNorm();
  const double scale = std::sqrt(ss / static_cast<double>(n));
  if (!(scale > 0.0)) return refusal<EllipsoidFit>(Status::ill_conditioned, "all observations are the same vector: no ellipsoid to fit");
  std::vector<Eigen::Vector3d> w(raw.size());
  for (std::size_t i = 0; i < raw.size(); ++i) w[i] = (raw[i] - mean) / scale;

  // 1. The algebraic quadric fit, unknowns (a, b, c, h, g, f, p, q, r) in the order of
  // symmetric_of: the diagonal, then xy, xz, yz, then the linear terms.
  Eigen::MatrixXd x(n, 9);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d& v = w[static_cast<std::size_t>(i)];
    x.row(i) << v.x() * v.x(), v.y() * v.y(), v.z() * v.z(), 2.0 * v.x() * v.y(), 2.0 * v.x() * v.z(),
        2.0 * v.y() * v.z(), 2.0 * v.x(), 2.0 * v.y(), 2.0 * v.z();
  }
  const ScaledLeastSquares ls = scaled_least_squares(x, Eigen::VectorXd::Ones(n));
  EllipsoidFit fit;
  fit.linear_condition_number = ls.condition_number;
  if (!(ls.condition_number <= options.max_condition_number))
    return refusal<EllipsoidFit>(Status::ill_conditioned, "the poses do not determine an ellipsoid: condition number " +
                                               text::significant(ls.condition_number, 3) + " (limit " +
                                               text::significant(options.max_condition_number, 3) +
                                               "); use clearly different orientations");
  const Eigen::Matrix3d q = symmetric_of(ls.x);
  const Eigen::Vector3d p = ls.x.tail<3>();
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(q);
  const std::string not_ellipsoid =
      "the data do not lie on an ellipsoid (the fitted quadric is not one); use clearly different orientations, "
      "each held still";
  if (!lu.isInvertible()) return refusal<EllipsoidFit>(Status::ill_conditioned, not_ellipsoid);
  const Eigen::Vector3d centre_w = -lu.solve(p);
  const double k = 1.0 - p.dot(centre_w);  // 1 + p^T Q^-1 p
  const auto root = k != 0.0 ? symmetric_sqrt(q / k) : std::nullopt;
  if (!root) return refusal<EllipsoidFit>(Status::ill_conditioned, not_ellipsoid);

  // In the scaled coordinates the calibrated vector in units of R is G'' w + o''; back in
  // raw units G = (R / s) G'', o = R o'' - G mean.
  const auto to_calibration = [&](const Eigen::Matrix3d& g_w, const Eigen::Vector3d& o_w) {
    Calibration c;
    c.sensor = sensor;
    c.method = Method::ellipsoid9;
    c.G = (reference_magnitude / scale) * g_w;
    c.o = reference_magnitude * o_w - c.G * mean;
    return c;
  };
  fit.linear = to_calibration(*root, -*root * centre_w);

  // 2. Levenberg-Marquardt on (G''_xx, G''_yy, G''_zz, G''_xy, G''_xz, G''_yz, o'').
  const numerics::ResidualFunction residuals = [&](const Eigen::VectorXd& par, Eigen::VectorXd& r, Eigen::MatrixXd& j) {
    const Eigen::Matrix3d g = symmetric_of(par);
    const Eigen::Vector3d o = par.tail<3>();
    r.resize(n);
    j.resize(n, 9);
    for (Eigen::Index i = 0; i < n; ++i) {
      const Eigen::Vector3d& v = w[static_cast<std::size_t>(i)];
      const Eigen::Vector3d cal = g * v + o;
      const double len = cal.norm();
      if (!(len > 0.0)) return false;
      const Eigen::Vector3d u = cal / len;
      r(i) = len - 1.0;
      // d|c| / dG_ab = u_a v_b; a symmetric entry moves G_ab and G_ba together.
      j.row(i) << u.x() * v.x(), u.y() * v.y(), u.z() * v.z(), u.x() * v.y() + u.y() * v.x(),
          u.x() * v.z() + u.z() * v.x(), u.y() * v.z() + u.z() * v.y(), u.x(), u.y(), u.z();
    }
    return true;
  };
  Eigen::VectorXd start(9);
  const Eigen::Vector3d o0 = -*root * centre_w;
  start << (*root)(0, 0), (*root)(1, 1), (*root)(2, 2), (*root)(0, 1), (*root)(0, 2), (*root)(1, 2), o0;
  const numerics::LmResult lm = numerics::levenberg_marquardt(residuals, start, options.lm);
  if (lm.status == numerics::LmStatus::bad_start) return refusal<EllipsoidFit>(Status::ill_conditioned, not_ellipsoid);
  fit.iterations = lm.iterations;
  fit.calibration = to_calibration(symmetric_of(lm.x), lm.x.tail<3>());
  fit.condition_number = scaled_condition_number(lm.jacobian);
  const double rms = reference_magnitude * std::sqrt(lm.rss / static_cast<double>(n));
  const bool converged = lm.status != numerics::LmStatus::max_iterations;
  fit.status = converged ? Status::ok : Status::not_converged;
  fit.message = "ellipsoid fit refined by Levenberg-Marquardt in " + std::to_string(lm.iterations) + " iterations" +
                (converged ? "" : " (not converged: " + lm.message + ")") + ", magnitude residual rms " +
                text::significant(rms, 3);
  return fit;
}

}  // namespace physiod::calibration
