// I-Calibration (seed eq. 3.17, 3.27 corrected, and the 12-parameter form) and the combined
// magnitude + inclination refinement (see the header).
#include "model/calibration/inclination_calibration.h"

#include <cmath>
#include <numbers>
#include <optional>
#include <vector>

#include "model/calibration/ellipsoid_fit.h"
#include "model/calibration/quality.h"
#include "model/common/units.h"
#include "model/text/number_format.h"

namespace physiod::calibration {
namespace {

// The largest ical12 condition number the combined fit starts from (see below).
constexpr double kMaxCombinedStartCondition = 100.0;

// The magnetometer data in centred, scaled coordinates w = (m - mean) / scale, and the
// calibrated field in units of F: m_cal / F = G'' w + o''.
struct Scaled {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  double scale = 0.0;
  std::vector<Eigen::Vector3d> w;
};

Scaled scaled_of(std::span<const Eigen::Vector3d> m) {
  Scaled s;
  for (const Eigen::Vector3d& v : m) s.mean += v;
  s.mean /= static_cast<double>(m.size());
  double ss = 0.0;
  for (const Eigen::Vector3d& v : m) ss += (v - s.mean).squaredNorm();
  s.scale = std::sqrt(ss / static_cast<double>(m.size()));
  s.w.reserve(m.size());
  for (const Eigen::Vector3d& v : m) s.w.push_back(s.scale > 0.0 ? Eigen::Vector3d((v - s.mean) / s.scale) : Eigen::Vector3d::Zero());
  return s;
}

Calibration calibration_of(const Eigen::Matrix3d& g_w, const Eigen::Vector3d& o_w, const Scaled& s, double field_uT,
                           Method method) {
  Calibration c;
  c.sensor = Sensor::mag;
  c.method = method;
  c.G = (field_uT / s.scale) * g_w;
  c.o = field_uT * o_w - c.G * s.mean;
  return c;
}

struct Linear {
  Eigen::Matrix3d g_w;
  Eigen::Vector3d o_w;
  double condition_number;
};

// The linear I-Calibration in scaled coordinates: u_i . (G'' w_i + o'') = -sin I.
Linear solve_linear(Method method, const std::vector<Eigen::Vector3d>& u, const Scaled& s, double sin_i) {
  const auto n = static_cast<Eigen::Index>(u.size());
  const int p = parameter_count(method);
  Eigen::MatrixXd x(n, p);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d& a = u[static_cast<std::size_t>(i)];
    const Eigen::Vector3d& m = s.w[static_cast<std::size_t>(i)];
    if (method == Method::ical6) {
      x.row(i) << a.x(), a.x() * m.x(), a.y(), a.y() * m.y(), a.z(), a.z() * m.z();
    } else if (method == Method::ical9) {
      x.row(i) << a.x() * m.x(), a.x(), a.y() * m.y(), a.y(), a.z() * m.z(), a.z(), a.x() * m.y() + a.y() * m.x(),
          a.x() * m.z() + a.z() * m.x(), a.y() * m.z() + a.z() * m.y();
    } else {
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) x(i, 3 * r + c) = a(r) * m(c);
      x.row(i).tail<3>() = a.transpose();
    }
  }
  const ScaledLeastSquares ls = scaled_least_squares(x, Eigen::VectorXd::Constant(n, -sin_i));
  Linear out;
  out.condition_number = ls.condition_number;
  const Eigen::VectorXd& b = ls.x;
  if (method == Method::ical6) {
    out.o_w << b(0), b(2), b(4);
    out.g_w = Eigen::Vector3d(b(1), b(3), b(5)).asDiagonal();
  } else if (method == Method::ical9) {
    out.o_w << b(1), b(3), b(5);
    out.g_w << b(0), b(6), b(7), b(6), b(2), b(8), b(7), b(8), b(4);
  } else {
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) out.g_w(r, c) = b(3 * r + c);
    out.o_w = b.tail<3>();
  }
  return out;
}

std::string conditioning_refusal(Method method, double cond, double limit) {
  return method_name(method, Sensor::mag) + " is ill-conditioned: condition number " + text::significant(cond, 3) +
         " (limit " + text::significant(limit, 3) + "); the poses do not determine its parameters, use clearly different " +
         "orientations and headings";
}

}  // namespace

std::string poses_too_alike_message(double spread, double min_up_spread, std::optional<double> condition_number) {
  return "the poses are too alike: the up directions do not span 3-D (rms component " + text::fixed(spread, 3) +
         " along the least covered direction, limit " + text::significant(min_up_spread, 2) + ", an even spread gives 0.58)" +
         (condition_number ? "; condition number " + text::significant(*condition_number, 3) : std::string()) +
         "; turn the sensor through clearly different orientations";
}

InclinationFit calibrate_inclination(std::span<const Eigen::Vector3d> accel_calibrated,
                                     std::span<const Eigen::Vector3d> mag_raw, const Reference& ref, Method method,
                                     const InclinationOptions& options) {
  const std::string name = method_name(method, Sensor::mag);
  if (method != Method::ical6 && method != Method::ical9 && method != Method::ical12 && method != Method::combined)
    return refusal<InclinationFit>(Status::invalid_input, name + " is not an inclination calibration (ical6, ical9, ical12, combined)");
  if (accel_calibrated.size() != mag_raw.size())
    return refusal<InclinationFit>(Status::invalid_input, std::to_string(accel_calibrated.size()) + " accelerometer and " +
                                             std::to_string(mag_raw.size()) + " magnetometer vectors: one of each per observation");
  for (std::size_t i = 0; i < mag_raw.size(); ++i) {
    if (!accel_calibrated[i].allFinite() || !mag_raw[i].allFinite())
      return refusal<InclinationFit>(Status::invalid_input, "observation " + std::to_string(i) + " is not finite (NaN or infinite)");
    if (!(accel_calibrated[i].norm() > 0.0))
      return refusal<InclinationFit>(Status::invalid_input, "observation " + std::to_string(i) + " has a zero acceleration: no up direction");
  }
  if (!std::isfinite(ref.field_uT) || !(ref.field_uT > 0.0))
    return refusal<InclinationFit>(Status::invalid_input, "the reference field must be positive and finite (is " + text::significant(ref.field_uT) + " uT)");
  if (!std::isfinite(ref.inclination_rad) || std::abs(ref.inclination_rad) > 0.5 * std::numbers::pi)
    return refusal<InclinationFit>(Status::invalid_input, "the reference inclination must be within +-90 deg (is " +
                                             text::significant(ref.inclination_rad * kDegPerRad) + " deg)");
  const int needed = minimum_observations(method);
  if (static_cast<int>(mag_raw.size()) < needed)
    return refusal<InclinationFit>(Status::too_few_observations,
                  std::to_string(mag_raw.size()) + " poses given, " + name + " needs at least " + std::to_string(needed));
  const double sin_i = std::sin(ref.inclination_rad);
  if (std::abs(sin_i) < options.min_abs_sin_inclination)
    return refusal<InclinationFit>(Status::ill_conditioned,
                  "the location is near the magnetic equator (inclination " + text::fixed(ref.inclination_rad * kDegPerRad, 1) +
                      " deg, |sin I| = " + text::fixed(std::abs(sin_i), 3) + " < " +
                      text::significant(options.min_abs_sin_inclination, 2) +
                      "): the inclination equation carries almost no scale information there; use a magnitude "
                      "calibration (ellipsoid9)");

  const auto n = static_cast<Eigen::Index>(mag_raw.size());
  std::vector<Eigen::Vector3d> u(mag_raw.size());
  for (std::size_t i = 0; i < u.size(); ++i) u[i] = accel_calibrated[i].normalized();
  const Scaled s = scaled_of(mag_raw);
  if (!(s.scale > 0.0))
    return refusal<InclinationFit>(Status::ill_conditioned, "all magnetometer observations are the same vector: nothing to calibrate");

  // The linear solve of the method itself, or of ical9 for the combined fit's conditioning.
  const Method linear_method = method == Method::combined ? Method::ical9 : method;
  const Linear lin = solve_linear(linear_method, u, s, sin_i);
  const double spread = direction_spread(u);
  if (!(spread >= options.min_up_spread))
    return refusal<InclinationFit>(Status::ill_conditioned, poses_too_alike_message(spread, options.min_up_spread, lin.condition_number));

  if (method != Method::combined) {
    if (!(lin.condition_number <= options.max_condition_number))
      return refusal<InclinationFit>(Status::ill_conditioned, conditioning_refusal(method, lin.condition_number, options.max_condition_number));
    InclinationFit fit;
    fit.status = Status::ok;
    fit.calibration = calibration_of(lin.g_w, lin.o_w, s, ref.field_uT, method);
    fit.condition_number = lin.condition_number;
    fit.iterations = 1;
    fit.start = method;
    fit.message = name + ": one linear least-squares solve, condition number " + text::significant(lin.condition_number, 3);
    return fit;
  }

  // combined: the start.
  InclinationFit fit;
  std::optional<Linear> start;
  std::string why;
  if (n >= minimum_observations(Method::ical12)) {
    const Linear l12 = solve_linear(Method::ical12, u, s, sin_i);
    // A start far from the solution can lead Levenberg-Marquardt into another basin: a
    // poorly conditioned ical12 (12 poses at headings chosen for ical9 alone reach 2e3) hands
    // over to ical9, which 12 poses determine well.
    if (l12.condition_number <= kMaxCombinedStartCondition) {
      start = l12;
      fit.start = Method::ical12;
    } else {
      why = "ical12 ill-conditioned (condition number " + text::significant(l12.condition_number, 3) + "); ";
    }
  } else {
    why = std::to_string(n) + " poses are too few for ical12; ";
  }
  if (!start && lin.condition_number <= options.max_condition_number) {
    start = lin;
    fit.start = Method::ical9;
  } else if (!start) {
    why += "ical9 ill-conditioned (condition number " + text::significant(lin.condition_number, 3) + "); ";
    const EllipsoidFit e = fit_ellipsoid(mag_raw, ref.field_uT, Sensor::mag, {options.lm, options.max_condition_number});
    if (e.status != Status::ok)
      return refusal<InclinationFit>(Status::ill_conditioned, "combined has no start: " + why + "ellipsoid9: " + e.message);
    // Into the scaled coordinates: G'' = s G / F, o'' = (G mean + o) / F.
    start = Linear{e.calibration.G * (s.scale / ref.field_uT), (e.calibration.G * s.mean + e.calibration.o) / ref.field_uT,
                   e.condition_number};
    fit.start = Method::ellipsoid9;
  }

  const numerics::ResidualFunction residuals = [&](const Eigen::VectorXd& par, Eigen::VectorXd& r, Eigen::MatrixXd& j) {
    Eigen::Matrix3d g;
    g << par(0), par(1), par(2), par(3), par(4), par(5), par(6), par(7), par(8);
    const Eigen::Vector3d o = par.tail<3>();
    r.resize(2 * n);
    j.setZero(2 * n, 12);
    for (Eigen::Index i = 0; i < n; ++i) {
      const Eigen::Vector3d& w = s.w[static_cast<std::size_t>(i)];
      const Eigen::Vector3d& a = u[static_cast<std::size_t>(i)];
      const Eigen::Vector3d c = g * w + o;
      const double len = c.norm();
      if (!(len > 0.0)) return false;
      const Eigen::Vector3d nc = c / len;
      // (|c| - F) / F in units of F is |c| - 1, with gradient nc; the dip residual
      // a . c / |c| + sin I has gradient (a - (a . nc) nc) / |c|.
      r(2 * i) = len - 1.0;
      r(2 * i + 1) = a.dot(nc) + sin_i;
      const Eigen::Vector3d dip_grad = (a - a.dot(nc) * nc) / len;
      for (int row = 0; row < 3; ++row) {
        for (int col = 0; col < 3; ++col) {
          j(2 * i, 3 * row + col) = nc(row) * w(col);
          j(2 * i + 1, 3 * row + col) = dip_grad(row) * w(col);
        }
        j(2 * i, 9 + row) = nc(row);
        j(2 * i + 1, 9 + row) = dip_grad(row);
      }
    }
    return true;
  };
  Eigen::VectorXd x0(12);
  x0 << start->g_w(0, 0), start->g_w(0, 1), start->g_w(0, 2), start->g_w(1, 0), start->g_w(1, 1), start->g_w(1, 2),
      start->g_w(2, 0), start->g_w(2, 1), start->g_w(2, 2), start->o_w;
  const numerics::LmResult lm = numerics::levenberg_marquardt(residuals, x0, options.lm);
  if (lm.status == numerics::LmStatus::bad_start)
    return refusal<InclinationFit>(Status::ill_conditioned, "combined: the " + method_name(fit.start, Sensor::mag) +
                                               " start maps an observation to a zero field");
  Eigen::Matrix3d g;
  g << lm.x(0), lm.x(1), lm.x(2), lm.x(3), lm.x(4), lm.x(5), lm.x(6), lm.x(7), lm.x(8);
  fit.calibration = calibration_of(g, lm.x.tail<3>(), s, ref.field_uT, Method::combined);
  fit.condition_number = scaled_condition_number(lm.jacobian);
  fit.iterations = lm.iterations;
  const bool converged = lm.status != numerics::LmStatus::max_iterations;
  fit.status = converged ? Status::ok : Status::not_converged;
  fit.message = "combined magnitude + inclination fit from the " + method_name(fit.start, Sensor::mag) + " start (" + why +
                std::to_string(lm.iterations) + " Levenberg-Marquardt iterations" +
                (converged ? "" : ", not converged: " + lm.message) + ")";
  return fit;
}

}  // namespace physiod::calibration
