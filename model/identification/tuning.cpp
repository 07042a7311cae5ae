// Hyperparameter selection: marginal likelihood (BFGS, analytic gradient), GCV, SURE,
// the seed's lambda grid, and fixed values.
#include "model/identification/tuning.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "model/identification/marginal_likelihood.h"
#include "model/identification/optimize.h"

namespace physiod::identification {

std::string_view to_string(Tuning t) {
  switch (t) {
    case Tuning::fixed: return "fixed";
    case Tuning::ml: return "ml";
    case Tuning::gcv: return "gcv";
    case Tuning::sure: return "sure";
    case Tuning::grid: return "grid";
  }
  return "?";
}

std::string_view to_string(NoiseMode m) { return m == NoiseMode::joint ? "joint" : "least_squares"; }

std::vector<double> default_lambda_grid() {
  return {0.9, 0.95, 0.97, 0.98, 0.985, 0.987, 0.99, 0.992, 0.995, 0.997, 0.9975, 0.9978, 0.998, 0.9985, 0.999};
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// The domain the optimiser may visit. Beyond lambda = 0.9995 an n = 400 kernel no longer
// decays over its window, below 0.01 it is a single tap; |rho| near 1 is degenerate.
constexpr double kLambdaMin = 0.01, kLambdaMax = 0.9995, kRhoMax = 0.999, kLogMax = 60.0;

double logit(double p) { return std::log(p / (1.0 - p)); }
double sigmoid(double z) { return 1.0 / (1.0 + std::exp(-z)); }

bool in_domain(KernelKind kind, const Hyper& h) {
  return h.kernel.lambda >= kLambdaMin && h.kernel.lambda <= kLambdaMax && std::abs(std::log(h.kernel.c)) < kLogMax &&
         (!has_rho(kind) || std::abs(h.kernel.rho) <= kRhoMax) && h.sigma2 > 0 && std::isfinite(h.sigma2) &&
         std::abs(std::log(h.sigma2)) < kLogMax;
}

}  // namespace

Eigen::VectorXd project_into_domain(KernelKind kind, NoiseMode noise, Eigen::VectorXd z) {
  constexpr double kInside = 1e-6;  // margin in z
  int i = 0;
  z(i) = std::clamp(z(i), -kLogMax + 1.0, kLogMax - 1.0);
  ++i;
  z(i) = std::clamp(z(i), logit(kLambdaMin) + kInside, logit(kLambdaMax) - kInside);
  ++i;
  if (has_rho(kind)) {
    z(i) = std::clamp(z(i), -std::atanh(kRhoMax) + kInside, std::atanh(kRhoMax) - kInside);
    ++i;
  }
  if (noise == NoiseMode::joint) z(i) = std::clamp(z(i), -kLogMax + 1.0, kLogMax - 1.0);
  return z;
}

namespace {

// <A, B> for symmetric A of which only the lower triangle is valid.
double inner_lower(const Eigen::MatrixXd& A_lower, const Eigen::MatrixXd& B) {
  const Eigen::Index n = A_lower.rows();
  double s = 0.0;
  for (Eigen::Index j = 0; j < n; ++j) {
    s += A_lower(j, j) * B(j, j);
    s += 2.0 * A_lower.col(j).tail(n - j - 1).dot(B.col(j).tail(n - j - 1));
  }
  return s;
}

// A data-scaled kernel scale: the c that makes the prior's expected output energy on the
// range of Phi, tr(R1 P R1^T), match what the data show above the noise.
double scaled_c(const Eigen::MatrixXd& H, KernelKind kind, KernelParams k, double sigma2, const QrData& d) {
  k.c = 1.0;
  const Eigen::MatrixXd P = kernel_matrix(kind, k, static_cast<int>(d.R1.rows()));
  const double energy = (H.array() * P.array()).sum();
  const double signal = std::max(d.r2.squaredNorm() - static_cast<double>(d.R1.rows()) * sigma2,
                                 0.01 * d.r2.squaredNorm());
  return energy > 0 ? std::clamp(signal / energy, 1e-20, 1e20) : 1.0;
}

double criterion_at(const QrData& d, KernelKind kind, const Hyper& h, Tuning t) {
  if (!in_domain(kind, h)) return kInf;
  const Evaluation e = evaluate(d, kind, h.kernel, h.sigma2, {.dof = t == Tuning::gcv || t == Tuning::sure});
  switch (t) {
    case Tuning::gcv: return gcv(e, d.n_samples);
    case Tuning::sure: return sure(e, h.sigma2);
    case Tuning::grid: return e.rss;  // best fit ratio = least RSS on the estimation data
    default: return e.neg2_log_marglik;
  }
}

}  // namespace

int z_size(KernelKind kind, NoiseMode noise) {
  return 2 + (has_rho(kind) ? 1 : 0) + (noise == NoiseMode::joint ? 1 : 0);
}

Eigen::VectorXd to_z(KernelKind kind, NoiseMode noise, const Hyper& h) {
  Eigen::VectorXd z(z_size(kind, noise));
  int i = 0;
  z(i++) = std::log(h.kernel.c);
  z(i++) = logit(h.kernel.lambda);
  if (has_rho(kind)) z(i++) = std::atanh(h.kernel.rho);
  if (noise == NoiseMode::joint) z(i++) = std::log(h.sigma2);
  return z;
}

Hyper from_z(KernelKind kind, NoiseMode noise, const Eigen::VectorXd& z, double fixed_sigma2) {
  Hyper h;
  int i = 0;
  h.kernel.c = std::exp(z(i++));
  h.kernel.lambda = sigmoid(z(i++));
  if (has_rho(kind)) h.kernel.rho = std::tanh(z(i++));
  h.sigma2 = noise == NoiseMode::joint ? std::exp(z(i++)) : fixed_sigma2;
  return h;
}

CostGradient ml_cost_gradient(const QrData& d, KernelKind kind, NoiseMode noise, const Eigen::VectorXd& z,
                              double fixed_sigma2) {
  CostGradient out;
  out.grad = Eigen::VectorXd::Zero(z.size());
  const Hyper h = from_z(kind, noise, z, fixed_sigma2);
  if (!in_domain(kind, h)) {
    out.cost = kInf;
    return out;
  }
  const int n = static_cast<int>(d.R1.rows());
  const double s2 = h.sigma2;
  const auto R1 = d.R1.triangularView<Eigen::Upper>();
  const Eigen::MatrixXd P = kernel_matrix(kind, h.kernel, n);
  const Eigen::MatrixXd RP = times_kernel(d.R1, kind, h.kernel);
  const SpdFactor f(data_covariance(d.R1, RP, s2));
  const Eigen::VectorXd v = f.solve(d.r2);
  const double N = d.n_samples;
  out.cost = d.r2.dot(v) + d.r3 * d.r3 / s2 + (N - n) * std::log(s2) + f.log_det();
  out.theta.noalias() = RP.transpose() * v;
  out.rss = s2 * s2 * v.squaredNorm() + d.r3 * d.r3;
  out.factor = f.status();

  // d(-2 log p)/d eta = tr(Q^-1 dQ) - v^T dQ v with dQ = R1 dP R1^T:
  //   = <W, dP> - a^T dP a,  W = R1^T Q^-1 R1,  a = R1^T v.
  const Eigen::MatrixXd W = f.whitened_gram_upper(d.R1);
  const Eigen::VectorXd a = R1.transpose() * v;
  auto directional = [&](const Eigen::MatrixXd& dP) { return inner_lower(W, dP) - a.dot(dP * a); };
  int i = 0;
  out.grad(i++) = directional(P);  // dP/dlog c = P
  out.grad(i++) = directional(kernel_dlambda(kind, h.kernel, n)) * h.kernel.lambda * (1.0 - h.kernel.lambda);
  if (has_rho(kind)) out.grad(i++) = directional(kernel_drho(h.kernel, n)) * (1.0 - h.kernel.rho * h.kernel.rho);
  if (noise == NoiseMode::joint) {
    const double dcost_ds2 = f.inverse_trace() - v.squaredNorm() - d.r3 * d.r3 / (s2 * s2) + (N - n) / s2;
    out.grad(i++) = dcost_ds2 * s2;
  }
  return out;
}

TuneResult tune(const QrData& d, KernelKind kind, const Hyper& start, const TuneOptions& options) {
  TuneResult r;
  r.hyper = start;
  if (options.tuning == Tuning::fixed) {
    r.criterion = criterion_at(d, kind, start, Tuning::ml);
    r.evaluations = 1;
    r.message = "fixed hyperparameters";
    return r;
  }
  if (options.tuning == Tuning::grid) {
    const std::vector<double> grid = options.grid_lambdas.empty() ? default_lambda_grid() : options.grid_lambdas;
    r.criterion = kInf;
    for (double lambda : grid) {
      Hyper h = start;
      h.kernel.lambda = lambda;
      const double v = criterion_at(d, kind, h, Tuning::grid);
      ++r.evaluations;
      if (v < r.criterion) r.criterion = v, r.hyper = h;
    }
    r.message = "lambda grid by fit on the estimation data";
    return r;
  }

  // Multi-start: score a grid of starting points (lambda x rho), refine the best, and
  // refine the second best too when it is not a grid neighbour of the best: a separate
  // basin. Neighbouring starts share a basin on every record we have tried, and a second
  // refinement there only costs another dozen O(n^3) evaluations to find the same optimum.
  const Eigen::MatrixXd H = d.R1.transpose() * d.R1;
  const NoiseMode noise = options.tuning == Tuning::ml ? options.noise : NoiseMode::least_squares;
  struct Start {
    Hyper h;
    double value;
    int lambda_index, rho_index;
  };
  std::vector<Start> starts;
  const std::vector<double> rhos = has_rho(kind) ? std::vector<double>{0.5, 0.9} : std::vector<double>{0.0};
  const std::vector<double> lambdas{0.9, 0.95, 0.98, 0.99, 0.997};
  for (std::size_t li = 0; li < lambdas.size(); ++li) {
    for (std::size_t ri = 0; ri < rhos.size(); ++ri) {
      Hyper h = start;
      h.kernel.lambda = lambdas[li];
      h.kernel.rho = rhos[ri];
      h.kernel.c = scaled_c(H, kind, h.kernel, h.sigma2, d);
      starts.push_back({h, criterion_at(d, kind, h, options.tuning), static_cast<int>(li), static_cast<int>(ri)});
      ++r.evaluations;
    }
  }
  std::sort(starts.begin(), starts.end(), [](const Start& a, const Start& b) { return a.value < b.value; });
  const bool second_basin = starts.size() > 1 && (std::abs(starts[0].lambda_index - starts[1].lambda_index) > 1 ||
                                                  std::abs(starts[0].rho_index - starts[1].rho_index) > 1);

  MinimizeOptions mo;
  mo.max_iterations = options.max_iterations;
  r.criterion = kInf;
  const std::size_t refine = second_basin ? 2 : 1;
  for (std::size_t s = 0; s < refine; ++s) {
    if (!std::isfinite(starts[s].value)) continue;
    const Eigen::VectorXd z0 = to_z(kind, noise, starts[s].h);
    MinimizeResult m;
    if (options.tuning == Tuning::ml) {
      m = minimize_bfgs(
          [&](const Eigen::VectorXd& z, Eigen::VectorXd& g) {
            CostGradient cg = ml_cost_gradient(d, kind, noise, z, start.sigma2);
            g = cg.grad;
            return cg.cost;
          },
          z0, mo);
    } else {
      m = minimize_nelder_mead(
          [&](const Eigen::VectorXd& z) {
            return criterion_at(d, kind, from_z(kind, noise, z, start.sigma2), options.tuning);
          },
          z0, mo);
    }
    r.evaluations += m.evaluations;
    if (m.value < r.criterion) {
      r.criterion = m.value;
      r.hyper = from_z(kind, noise, m.x, start.sigma2);
      r.iterations = m.iterations;
      r.converged = m.converged;
    }
  }
  if (!std::isfinite(r.criterion)) {
    r.converged = false;
    r.message = "no finite criterion at any start";
  } else {
    r.message = std::string(to_string(options.tuning)) + (r.converged ? " converged" : " stopped before convergence") +
                " after " + std::to_string(r.iterations) + " iterations (" + std::to_string(r.evaluations) +
                " evaluations)";
  }
  return r;
}

}  // namespace physiod::identification
