// Magnitude-based calibration by the seed's Algorithm 1 (eq. 3.2 to 3.10), 6 and 9
// parameters (see the header for the model and the convergence argument).
#include "model/calibration/magnitude_calibration.h"

#include <cmath>

#include "model/calibration/quality.h"
#include "model/text/number_format.h"

namespace physiod::calibration {
namespace {

// Rows of eq. 3.6 (magnitude6) or of the symmetric generalisation (magnitude9).
Eigen::MatrixXd regressor(std::span<const Eigen::Vector3d> raw, bool nine) {
  Eigen::MatrixXd x(static_cast<Eigen::Index>(raw.size()), nine ? 9 : 6);
  for (std::size_t i = 0; i < raw.size(); ++i) {
    const Eigen::Vector3d& v = raw[i];
    const auto r = static_cast<Eigen::Index>(i);
    if (nine) {
      x.row(r) << v.x() * v.x(), v.y() * v.y(), v.z() * v.z(), 2.0 * v.x() * v.y(), 2.0 * v.x() * v.z(),
          2.0 * v.y() * v.z(), v.x(), v.y(), v.z();
    } else {
      x.row(r) << v.x(), v.y(), v.z(), v.x() * v.x(), v.y() * v.y(), v.z() * v.z();
    }
  }
  return x;
}

// A = G^T G (diagonal for magnitude6) and b = 2 A O of one beta.
struct Quadric {
  Eigen::Matrix3d a;
  Eigen::Vector3d b;
};

Quadric quadric_of(const Eigen::VectorXd& beta, bool nine) {
  Quadric q;
  if (nine) {
    q.a << beta(0), beta(3), beta(4), beta(3), beta(1), beta(5), beta(4), beta(5), beta(2);
    q.b = beta.tail<3>();
  } else {
    q.a = beta.tail<3>().asDiagonal();
    q.b = beta.head<3>();
  }
  return q;
}

bool positive_definite(const Eigen::Matrix3d& a) {
  if (!a.allFinite()) return false;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(a);
  return eig.info() == Eigen::Success && eig.eigenvalues().minCoeff() > 0.0;
}

// Eq. 3.9 generalised: O = A^-1 b / 2 and gamma = O^T A O = b^T O / 2. nullopt when A is
// singular (the sign of A is checked by the caller).
struct Update {
  Eigen::Vector3d offset;
  double gamma;
};

std::optional<Update> update_of(const Quadric& q) {
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(q.a);
  if (!q.a.allFinite() || !q.b.allFinite() || !lu.isInvertible()) return std::nullopt;
  Update u;
  u.offset = 0.5 * lu.solve(q.b);
  u.gamma = 0.5 * q.b.dot(u.offset);
  return u;
}

}  // namespace

std::optional<Eigen::Matrix3d> symmetric_sqrt(const Eigen::Matrix3d& a) {
  if (!a.allFinite()) return std::nullopt;
  const Eigen::Matrix3d sym = 0.5 * (a + a.transpose());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(sym);
  if (eig.info() != Eigen::Success || !(eig.eigenvalues().minCoeff() > 0.0)) return std::nullopt;
  return eig.eigenvectors() * eig.eigenvalues().cwiseSqrt().asDiagonal() * eig.eigenvectors().transpose();
}

MagnitudeFit calibrate_magnitude(std::span<const Eigen::Vector3d> raw, double reference_magnitude, Sensor sensor,
                                 Method method, const MagnitudeOptions& options) {
  if (method != Method::magnitude6 && method != Method::magnitude9)
    return refusal<MagnitudeFit>(Status::invalid_input, method_name(method, sensor) + " is not a magnitude calibration (mcal6/mcal9, accel6/accel9)");
  if (!std::isfinite(reference_magnitude) || !(reference_magnitude > 0.0))
    return refusal<MagnitudeFit>(Status::invalid_input, "the reference magnitude must be positive and finite (is " +
                                             text::significant(reference_magnitude) + ")");
  for (std::size_t i = 0; i < raw.size(); ++i)
    if (!raw[i].allFinite())
      return refusal<MagnitudeFit>(Status::invalid_input, "observation " + std::to_string(i) + " is not finite (NaN or infinite)");
  const int needed = minimum_observations(method);
  if (static_cast<int>(raw.size()) < needed)
    return refusal<MagnitudeFit>(Status::too_few_observations, std::to_string(raw.size()) + " poses given, " + method_name(method, sensor) +
                                                    " needs at least " + std::to_string(needed));

  const bool nine = method == Method::magnitude9;
  const Eigen::MatrixXd x = regressor(raw, nine);
  const double r2 = reference_magnitude * reference_magnitude;
  // Every solve of Algorithm 1 is beta(gamma) = X^+ (R^2 - gamma) 1 = (R^2 - gamma) c.
  const ScaledLeastSquares ls = scaled_least_squares(x, Eigen::VectorXd::Ones(x.rows()));
  MagnitudeFit fit;
  fit.condition_number = ls.condition_number;
  if (!(fit.condition_number <= options.max_condition_number))
    return refusal<MagnitudeFit>(Status::ill_conditioned,
                  "the poses do not determine the " + method_name(method, sensor) + " parameters: condition number " +
                      text::significant(fit.condition_number, 3) + " (limit " + text::significant(options.max_condition_number, 3) +
                      "); use clearly different orientations");
  const Eigen::VectorXd& c = ls.x;
  const Quadric qc = quadric_of(c, nine);
  const auto uc = update_of(qc);
  const std::string not_ellipsoid =
      "the data do not lie on an ellipsoid: " + std::string(nine ? "A = G^T G" : "the squared scales G_j^2") +
      " came out not positive definite; use clearly different orientations, each held still";
  if (!uc) return refusal<MagnitudeFit>(Status::ill_conditioned, not_ellipsoid);
  fit.contraction = uc->gamma;

  // Algorithm 1 as the seed runs it (eq. 3.8 to 3.10), while it converges: gamma^(0) = 0.
  double gamma = 0.0;
  bool converged = false;
  if (positive_definite(qc.a) && uc->gamma < 1.0) {
    while (fit.iterations < options.max_iterations) {
      const Eigen::VectorXd beta = (r2 - gamma) * c;  // the solve with gamma fixed
      const auto u = update_of(quadric_of(beta, nine));
      if (!u) break;
      ++fit.iterations;
      const double change = u->gamma - gamma;
      gamma = u->gamma;
      fit.gamma_history.push_back(gamma);
      if (std::abs(change) <= options.gamma_tolerance * r2) {
        converged = true;
        break;
      }
    }
  }
  if (!converged) {
    if (!(std::abs(1.0 + uc->gamma) > 0.0)) return refusal<MagnitudeFit>(Status::ill_conditioned, not_ellipsoid);
    gamma = r2 * uc->gamma / (1.0 + uc->gamma);
    fit.closed_form = true;
  }

  const Quadric q = quadric_of((r2 - gamma) * c, nine);  // eq. 3.10: the solve with the last gamma
  const auto u = update_of(q);
  const auto g = symmetric_sqrt(q.a);
  if (!u || !g || !positive_definite(q.a)) return refusal<MagnitudeFit>(Status::ill_conditioned, not_ellipsoid);
  fit.calibration.sensor = sensor;
  fit.calibration.method = method;
  fit.calibration.G = nine ? *g : Eigen::Matrix3d(g->diagonal().asDiagonal());
  fit.calibration.o = fit.calibration.G * u->offset;
  const double offset_fraction = std::sqrt(std::max(u->gamma, 0.0)) / reference_magnitude;
  fit.status = Status::ok;
  fit.message = converged ? "Algorithm 1 converged in " + std::to_string(fit.iterations) + " iterations (contraction " +
                                text::significant(fit.contraction, 3) + " per iteration)"
                          : "Algorithm 1's iteration does not converge here (the offset is " +
                                text::fixed(100.0 * offset_fraction, 0) +
                                " % of the reference; it converges only below 71 %): its fixed point was computed "
                                "in closed form, R^2 c / (1 + gamma(c)) with c the least-squares solution of X c = 1";
  return fit;
}

}  // namespace physiod::calibration
