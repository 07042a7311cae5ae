// Kernel matrices and their derivatives (METHOD.md section 2).
#include "model/identification/kernel.h"

#include <cmath>

namespace physiod::identification {

std::string_view to_string(KernelKind k) {
  switch (k) {
    case KernelKind::tc: return "tc";
    case KernelKind::ss: return "ss";
    case KernelKind::dc: return "dc";
    case KernelKind::di: return "di";
  }
  return "?";
}

std::optional<KernelKind> parse_kernel(std::string_view name) {
  for (KernelKind k : {KernelKind::tc, KernelKind::ss, KernelKind::dc, KernelKind::di})
    if (to_string(k) == name) return k;
  return std::nullopt;
}

namespace {

// pw[k] = lambda^k for k = 0..m. Powers below 1e-150 are set to zero: a kernel entry that
// small carries no prior mass, and keeping it would let products reach the subnormal range,
// where floating-point arithmetic is about a hundred times slower.
Eigen::VectorXd powers(double lambda, int m) {
  constexpr double kNegligible = 1e-150;
  Eigen::VectorXd pw(m + 1);
  pw(0) = 1.0;
  for (int k = 1; k <= m; ++k) {
    const double p = pw(k - 1) * lambda;
    pw(k) = std::abs(p) < kNegligible ? 0.0 : p;
  }
  return pw;
}

}  // namespace

Eigen::MatrixXd kernel_matrix(KernelKind kind, const KernelParams& p, int n) {
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(n, n);
  const double c = p.c;
  switch (kind) {
    case KernelKind::tc: {
      const Eigen::VectorXd pw = powers(p.lambda, n);
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) P(i, j) = c * pw(std::max(i, j) + 1);
      break;
    }
    case KernelKind::ss: {
      const Eigen::VectorXd pw = powers(p.lambda, n);
      // i + j + max(i,j) = 2 max + min, so P = c lambda^(2 max) (lambda^min / 2 - lambda^max / 6).
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
          const int mx = std::max(i, j) + 1, mn = std::min(i, j) + 1;
          P(i, j) = c * pw(mx) * pw(mx) * (pw(mn) / 2.0 - pw(mx) / 6.0);
        }
      break;
    }
    case KernelKind::dc: {
      const Eigen::VectorXd sq = powers(std::sqrt(p.lambda), 2 * n);
      const Eigen::VectorXd rp = powers(p.rho, n);
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) P(i, j) = c * sq(i + j + 2) * rp(std::abs(i - j));
      break;
    }
    case KernelKind::di: {
      const Eigen::VectorXd pw = powers(p.lambda, n);
      for (int i = 0; i < n; ++i) P(i, i) = c * pw(i + 1);
      break;
    }
  }
  return P;
}

Eigen::MatrixXd times_kernel(const Eigen::MatrixXd& A, KernelKind kind, const KernelParams& p) {
  const Eigen::Index rows = A.rows();
  const int n = static_cast<int>(A.cols());
  Eigen::MatrixXd out(rows, n);
  // Columns j = 0..n-1 are lags j + 1; the sums run over columns (contiguous in Eigen's
  // column-major storage), each a vector over the rows of A.
  switch (kind) {
    case KernelKind::tc: {
      // (A P)_j = c (lambda^(j+1) sum_{i<=j} A_i + sum_{i>j} lambda^(i+1) A_i)
      const Eigen::VectorXd pw = powers(p.lambda, n);
      Eigen::VectorXd below = Eigen::VectorXd::Zero(rows), above = Eigen::VectorXd::Zero(rows);
      for (int j = 0; j < n; ++j) {
        below += A.col(j);
        out.col(j) = pw(j + 1) * below;
      }
      for (int j = n - 1; j >= 0; --j) {
        out.col(j) += above;
        above += pw(j + 1) * A.col(j);
      }
      break;
    }
    case KernelKind::ss: {
      // With l_k = lambda^k: i <= j: l_(j+1)^2 l_(i+1) / 2 - l_(j+1)^3 / 6; i > j: the same with i, j exchanged.
      const Eigen::VectorXd pw = powers(p.lambda, n);
      Eigen::VectorXd s0 = Eigen::VectorXd::Zero(rows), s1 = Eigen::VectorXd::Zero(rows);
      Eigen::VectorXd t2 = Eigen::VectorXd::Zero(rows), t3 = Eigen::VectorXd::Zero(rows);
      for (int j = 0; j < n; ++j) {
        const double l = pw(j + 1);
        s0 += A.col(j);
        s1 += l * A.col(j);
        out.col(j) = (l * l / 2.0) * s1 - (l * l * l / 6.0) * s0;
      }
      for (int j = n - 1; j >= 0; --j) {
        const double l = pw(j + 1);
        out.col(j) += (l / 2.0) * t2 - t3 / 6.0;
        t2 += (l * l) * A.col(j);
        t3 += (l * l * l) * A.col(j);
      }
      break;
    }
    case KernelKind::dc: {
      // c sqrt(lambda)^(i+j+2) rho^|i-j|: forward and backward first-order recursions in rho
      // over sqrt(lambda)^(i+1) A_i, then the factor sqrt(lambda)^(j+1).
      const Eigen::VectorXd sq = powers(std::sqrt(p.lambda), n);
      Eigen::VectorXd fwd = Eigen::VectorXd::Zero(rows), bwd = Eigen::VectorXd::Zero(rows);
      for (int j = 0; j < n; ++j) {
        fwd = p.rho * fwd + sq(j + 1) * A.col(j);
        out.col(j) = fwd;
      }
      for (int j = n - 1; j >= 0; --j) {
        out.col(j) += bwd;
        bwd = p.rho * (bwd + sq(j + 1) * A.col(j));
        out.col(j) *= sq(j + 1);
      }
      break;
    }
    case KernelKind::di: {
      const Eigen::VectorXd pw = powers(p.lambda, n);
      out = A * pw.tail(n).asDiagonal();
      break;
    }
  }
  out *= p.c;
  return out;
}

Eigen::MatrixXd kernel_dlambda(KernelKind kind, const KernelParams& p, int n) {
  Eigen::MatrixXd D = Eigen::MatrixXd::Zero(n, n);
  const double c = p.c, l = p.lambda;
  const Eigen::VectorXd pw = powers(l, 3 * n + 1);
  // d/dl l^a = a l^(a-1)
  auto dpow = [&](int a) { return a == 0 ? 0.0 : a * pw(a - 1); };
  switch (kind) {
    case KernelKind::tc:
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) D(i, j) = c * dpow(std::max(i, j) + 1);
      break;
    case KernelKind::ss:
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
          const int mx = std::max(i, j) + 1, mn = std::min(i, j) + 1;
          D(i, j) = c * (dpow(2 * mx + mn) / 2.0 - dpow(3 * mx) / 6.0);
        }
      break;
    case KernelKind::dc: {
      const Eigen::VectorXd rp = powers(p.rho, n);
      const Eigen::VectorXd sq = powers(std::sqrt(l), 2 * n + 2);
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
          const double a = (i + j + 2) / 2.0;  // d/dl l^a = a l^a / l
          D(i, j) = c * a * sq(i + j + 2) / l * rp(std::abs(i - j));
        }
      break;
    }
    case KernelKind::di:
      for (int i = 0; i < n; ++i) D(i, i) = c * dpow(i + 1);
      break;
  }
  return D;
}

Eigen::MatrixXd kernel_drho(const KernelParams& p, int n) {
  Eigen::MatrixXd D(n, n);
  const Eigen::VectorXd sq = powers(std::sqrt(p.lambda), 2 * n + 2);
  const Eigen::VectorXd rp = powers(p.rho, n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int d = std::abs(i - j);
      D(i, j) = d == 0 ? 0.0 : p.c * sq(i + j + 2) * d * rp(d - 1);
    }
  return D;
}

}  // namespace physiod::identification
