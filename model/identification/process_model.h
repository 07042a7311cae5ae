// Fixed-order continuous-time process models with input delay, the classical comparison
// for the kernel-regularised FIR (seed 5.2.3: first-, second- and third-order models
// fitted with MATLAB's System Identification Toolbox; here the same model class, what
// MATLAB calls P1D / P2D / P3D):
//   G(s) = K e^(-L s) / ((1 + T1 s)(1 + T2 s)(1 + T3 s)),   order 1..3 real poles,
// fitted by output-error prediction-error minimisation on the 1-s grid: minimise
// sum_t (y(t) - y_hat(t; K, T, L))^2 where y_hat is the model simulated from the input
// alone (no output feedback), which is what "fit" then measures (seed eq. 4.12).
//
// Simulation: each first-order section is discretised exactly for a piecewise-constant
// input (zero-order hold), x(k+1) = a x(k) + (1 - a) v(k), a = exp(-ts / T), and the
// delayed input v(k) = u(k - L/ts) is interpolated linearly between samples (held at
// u(0) before the record), which keeps the cost smooth in L. Like the FIR, the output at
// k depends on inputs up to k - 1.
//
// Minimiser: Levenberg-Marquardt (Marquardt's diagonal scaling) in p = [K, log T_i, L],
// forward-difference Jacobian (at most 5 columns, each one O(N) simulation), L kept in
// [0, max_delay_s] and T_i in [0.1 s, 3000 s]; several starts derived from the step
// response's Time Index; the best is kept. Pure: Eigen and the standard library.
#pragma once

#include <Eigen/Dense>
#include <array>
#include <string>

namespace physiod::identification {

struct ProcessModelOptions {
  int order = 1;                 // 1, 2 or 3 poles
  double sample_time_s = 1.0;
  double max_delay_s = 60.0;
  int max_iterations = 200;      // per start
  // Starting point: the step response's Time Index (time to 75 %) and gain, e.g. from
  // the FIR model; <= 0: taken from the data by least squares on a first-order guess.
  double time_index_s = 0.0;
  double gain = 0.0;
};

enum class ProcessStatus { ok, not_converged, failed };
std::string to_string(ProcessStatus s);

struct ProcessModel {
  ProcessStatus status = ProcessStatus::failed;
  std::string message;
  int order = 0;
  double sample_time_s = 1.0;
  double gain = 0.0;                          // K, output units per input unit
  std::array<double, 3> time_constants_s{};   // T1 >= T2 >= T3 (s); unused ones 0
  double delay_s = 0.0;                       // L (s)
  double fit = 0.0;                           // seed eq. 4.12 on the estimation data
  double rss = 0.0;
  int iterations = 0;                         // of the winning start
  int evaluations = 0;                        // simulations in all
};

// u and y with their offsets removed (as the FIR model's baseline does), same length.
ProcessModel fit_process_model(const Eigen::VectorXd& u, const Eigen::VectorXd& y, const ProcessModelOptions& options);

// The model's output for input u (offsets removed, as in the fit).
Eigen::VectorXd simulate(const ProcessModel& m, const Eigen::VectorXd& u);

}  // namespace physiod::identification
