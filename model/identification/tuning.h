// Hyperparameter selection for kernel-regularised FIR estimation (METHOD.md section 2):
// fixed values, empirical Bayes (marginal likelihood, BFGS on analytic gradients),
// GCV and SURE (Nelder-Mead), and the seed's grid over lambda by fit ratio.
//
// The optimiser works in unconstrained coordinates
//   z = [log c, logit lambda, (DC) atanh rho, (joint noise) log sigma^2],
// so every step stays inside the kernel's domain. Multi-start: the cost is evaluated
// at a grid of starting lambdas (and rhos), each with a data-scaled c; the best start is
// refined, and the second best too when it is not the best's grid neighbour (another
// basin); the best refined optimum wins.
#pragma once

#include <Eigen/Dense>
#include <string>
#include <string_view>
#include <vector>

#include "model/identification/kernel.h"
#include "model/identification/marginal_likelihood.h"
#include "model/identification/regression.h"

namespace physiod::identification {

enum class Tuning { fixed, ml, gcv, sure, grid };
std::string_view to_string(Tuning t);

// How sigma^2 is chosen under marginal-likelihood tuning.
enum class NoiseMode {
  least_squares,  // fixed at r3^2 / (N - n), the unregularised FIR residual variance
  joint,          // a fourth hyperparameter of the marginal likelihood
};
std::string_view to_string(NoiseMode m);

struct Hyper {
  KernelParams kernel;
  double sigma2 = 1.0;
};

struct TuneOptions {
  Tuning tuning = Tuning::ml;
  NoiseMode noise = NoiseMode::least_squares;
  int max_iterations = 100;                 // per refined start
  std::vector<double> grid_lambdas;         // grid tuning; empty: the default grid
};

struct TuneResult {
  Hyper hyper;
  double criterion = 0.0;   // the minimised value (-2 log p, GCV, SURE) or -fit for grid
  int evaluations = 0;      // O(n^3) evaluations spent
  int iterations = 0;       // optimiser iterations of the winning start
  bool converged = true;
  std::string message;
};

// `start` gives sigma^2 (unless joint) and, for fixed and grid tuning, the kernel values.
TuneResult tune(const QrData& d, KernelKind kind, const Hyper& start, const TuneOptions& options);

// The marginal-likelihood cost and its gradient in z coordinates; the building block of
// both the batch optimiser and the live (one-step-per-sample) re-tuning.
struct CostGradient {
  double cost = 0.0;
  Eigen::VectorXd grad;
  // The estimate at z, a by-product (O(n^2) more): theta = P R1^T Q^-1 r2 and its RSS.
  Eigen::VectorXd theta;
  double rss = 0.0;
  FactorStatus factor = FactorStatus::cholesky;
};
int z_size(KernelKind kind, NoiseMode noise);
Eigen::VectorXd to_z(KernelKind kind, NoiseMode noise, const Hyper& h);
// sigma2 is taken from z when noise is joint, else from `fixed_sigma2`.
Hyper from_z(KernelKind kind, NoiseMode noise, const Eigen::VectorXd& z, double fixed_sigma2);
// z moved just inside the domain where the cost is finite (lambda in [0.01, 0.9995],
// |rho| <= 0.999, |log c| and |log sigma^2| < 60), so that a step towards an optimum on
// the boundary is shortened rather than lost.
Eigen::VectorXd project_into_domain(KernelKind kind, NoiseMode noise, Eigen::VectorXd z);
CostGradient ml_cost_gradient(const QrData& d, KernelKind kind, NoiseMode noise, const Eigen::VectorXd& z,
                              double fixed_sigma2);

// The default lambda grid of grid tuning.
std::vector<double> default_lambda_grid();

}  // namespace physiod::identification
