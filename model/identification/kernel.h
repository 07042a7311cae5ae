// Kernels (prior covariances) of FIR impulse responses: TC, SS, DC, DI.
// METHOD.md section 2 (the SS kernel in its corrected, positive semidefinite form;
// the seed's eq. 4.8 drops the lambda^(i+j) factor). Indices i, j = 1..n (lags in samples).
//   TC: c lambda^max(i,j)
//   SS: c (lambda^(i+j+max(i,j)) / 2 - lambda^(3 max(i,j)) / 6)
//   DC: c lambda^((i+j)/2) rho^|i-j|,  |rho| < 1
//   DI: c lambda^i on the diagonal
// P is never inverted or factored by the estimator (see marginal_likelihood.h): only
// products with it are formed, so its huge condition number (1e12 to 1e22) is harmless.
// Every kernel is semiseparable (below and above its diagonal, each entry is a product of
// a function of i and a function of j), so A P costs O(rows(A) n) by running sums along
// the lag instead of the O(rows(A) n^2) of a dense product: times_kernel().
#pragma once

#include <Eigen/Dense>
#include <optional>
#include <string_view>

namespace physiod::identification {

enum class KernelKind { tc, ss, dc, di };

std::string_view to_string(KernelKind k);
std::optional<KernelKind> parse_kernel(std::string_view name);

struct KernelParams {
  double c = 1.0;        // scale, > 0 (output units^2 per input unit^2)
  double lambda = 0.9;   // decay per sample, in (0, 1)
  double rho = 0.0;      // DC only: correlation of neighbouring lags, in (-1, 1)
};

// Whether rho is a hyperparameter of this kernel.
inline bool has_rho(KernelKind k) { return k == KernelKind::dc; }

// The n x n kernel matrix.
Eigen::MatrixXd kernel_matrix(KernelKind kind, const KernelParams& p, int n);

// A P for the n x n kernel matrix P, n = A.cols(), by running sums (TC: 2, SS: 4, DC: two
// first-order recursions, DI: a scaling). Equal to A * kernel_matrix(kind, p, n) to rounding.
Eigen::MatrixXd times_kernel(const Eigen::MatrixXd& A, KernelKind kind, const KernelParams& p);

// dP/dlambda and (DC) dP/drho, elementwise closed forms. dP/dc = P / c.
Eigen::MatrixXd kernel_dlambda(KernelKind kind, const KernelParams& p, int n);
Eigen::MatrixXd kernel_drho(const KernelParams& p, int n);

}  // namespace physiod::identification
