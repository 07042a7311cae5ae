// Small unconstrained minimisers for a handful of hyperparameters: BFGS with an Armijo
// backtracking line search (analytic gradients), and Nelder-Mead (criteria without them).
#pragma once

#include <Eigen/Dense>
#include <functional>

namespace physiod::identification {

struct MinimizeResult {
  Eigen::VectorXd x;
  double value = 0.0;
  int iterations = 0;
  int evaluations = 0;
  bool converged = false;
};

// f returns the value and fills grad; a non-finite value means "outside the domain".
using CostWithGradient = std::function<double(const Eigen::VectorXd& x, Eigen::VectorXd& grad)>;
using Cost = std::function<double(const Eigen::VectorXd& x)>;

struct MinimizeOptions {
  int max_iterations = 100;
  double gradient_tolerance = 1e-3;   // on |grad|_inf
  double value_tolerance = 1e-7;      // relative change of the value
  double max_step = 2.0;              // longest step in x (the z coordinates are logs and logits)
  double first_step = 0.25;           // longest first step, before any curvature is known
  double initial_simplex = 0.5;       // Nelder-Mead
};

MinimizeResult minimize_bfgs(const CostWithGradient& f, const Eigen::VectorXd& x0, const MinimizeOptions& o = {});
MinimizeResult minimize_nelder_mead(const Cost& f, const Eigen::VectorXd& x0, const MinimizeOptions& o = {});

}  // namespace physiod::identification
