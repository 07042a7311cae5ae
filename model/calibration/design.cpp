// Experimental design figures and the D-optimal approximate design (see design.h for the
// models, the formulas and the algorithm with its references).
#include "model/calibration/design.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>

#include "model/common/units.h"

namespace physiod::calibration {
namespace {

constexpr int kMaxP = 9;
// p x p matrices and rows of fixed capacity (no heap).
using Row = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxP, 1>;
using Vec9 = Eigen::Matrix<double, kMaxP, 1>;
using Mat9 = Eigen::Matrix<double, kMaxP, kMaxP>;
using Square = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxP, kMaxP>;
using Chol = Eigen::LLT<Square>;

// M is singular when its smallest eigenvalue is below this fraction of its largest: far
// below any real design (the poor ones here are ~1e-3) and far above rounding (~1e-15).
constexpr double kSingularRatio = 1e-10;
// Local maxima of d refined from the kSeeds best grid points at least kSeedSeparation grid
// spacings apart.
constexpr int kSeeds = 12;
constexpr double kSeedSeparation = 2.0;
// A pattern search stops when its step (radians) is below kMinStepRad: d is smooth (a
// polynomial of degree <= 4 in R), so its maximum is then right to ~1e-13 relative. The
// moves of the candidates between rounds need less (the next round goes on from there).
constexpr double kMinStepRad = 1e-7;
constexpr double kMoveMinStepRad = 1e-5;
// A move of a pattern search must gain this much (relative): see climb().
constexpr double kMinGain = 1e-14;
// Each round of weights stops at max d over the candidates <= p (1 + kInnerTolerance), or
// after kGridIterations (round 0: the whole grid, each update costs grid size x p^2) or
// kInnerIterations (later rounds, on a few dozen candidates) updates; at most kRounds rounds.
constexpr double kInnerTolerance = 1e-7;
constexpr int kGridIterations = 300;
constexpr int kInnerIterations = 300;
constexpr int kRounds = 100;
// Between rounds, candidates with a weight under kDropWeight times the largest go, and
// candidates closer than kMergeDistanceRad become one.
constexpr double kDropWeight = 1e-3;
constexpr double kMergeDistanceRad = 1e-3;

bool is_direction_model(DesignModel m) { return !needs_heading(m); }

double inclination_rad(const DesignOptions& o) { return o.inclination_deg * kRadPerDeg; }

bool inclination_ok(DesignModel model, const DesignOptions& o, std::string& message) {
  if (is_direction_model(model)) return true;
  if (!std::isfinite(o.inclination_deg) || std::abs(o.inclination_deg) > 90.0) {
    message = "the inclination must be a finite angle in [-90, 90] deg";
    return false;
  }
  return true;
}

// The row, zero-padded to 9 entries (fixed size: the searches below evaluate rows millions
// of times).
Vec9 row9(DesignModel model, const Eigen::Matrix3d& r, double incl_rad) {
  const Eigen::Vector3d u = r.row(2).transpose();  // R^T (0, 0, 1)
  Vec9 f = Vec9::Zero();
  switch (model) {
    case DesignModel::accel6:
    case DesignModel::mcal6:
      f.head<6>() << u.x(), u.y(), u.z(), u.x() * u.x(), u.y() * u.y(), u.z() * u.z();
      break;
    case DesignModel::accel9:
    case DesignModel::ellipsoid9:
      f << u.x() * u.x(), u.y() * u.y(), u.z() * u.z(), 2.0 * u.x() * u.y(), 2.0 * u.x() * u.z(), 2.0 * u.y() * u.z(),
          u.x(), u.y(), u.z();
      break;
    case DesignModel::ical6: {
      const Eigen::Vector3d m = field_direction_in_sensor(r, incl_rad);
      f.head<6>() << u.x(), u.x() * m.x(), u.y(), u.y() * m.y(), u.z(), u.z() * m.z();
      break;
    }
    case DesignModel::ical9: {
      const Eigen::Vector3d m = field_direction_in_sensor(r, incl_rad);
      f << u.x() * m.x(), u.x(), u.y() * m.y(), u.y(), u.z() * m.z(), u.z(), u.x() * m.y() + u.y() * m.x(),
          u.x() * m.z() + u.z() * m.x(), u.y() * m.z() + u.z() * m.y();
      break;
    }
  }
  return f;
}

Row row_of(DesignModel model, const Eigen::Matrix3d& r, double incl_rad) {
  return row9(model, r, incl_rad).head(parameter_count(model));
}

Eigen::Matrix3d pose_rotation(const Pose& pose) { return sensor_to_level(pose.up, pose.heading_deg.value_or(0.0) * kRadPerDeg); }

// The grid of the domain: up directions (x headings for SO(3)) as rotations.
std::vector<Eigen::Matrix3d> domain_grid(DesignModel model) {
  std::vector<Eigen::Matrix3d> g;
  if (is_direction_model(model)) {
    for (const Eigen::Vector3d& u : fibonacci_sphere(kSphereGridPoints)) g.push_back(sensor_to_level(u, 0.0));
  } else {
    for (const Eigen::Vector3d& u : fibonacci_sphere(kSo3GridUps))
      for (int k = 0; k < kSo3GridHeadings; ++k)
        g.push_back(sensor_to_level(u, 2.0 * std::numbers::pi * k / kSo3GridHeadings));
  }
  return g;
}

// Angle between neighbouring grid up directions (radians): sqrt(area per point).
double grid_spacing(DesignModel model) {
  return std::sqrt(4.0 * std::numbers::pi / (is_direction_model(model) ? kSphereGridPoints : kSo3GridUps));
}

// Distance between two poses: the angle between the ups for the direction models, the
// rotation angle between the poses for SO(3).
double point_distance(DesignModel model, const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  if (is_direction_model(model)) return std::acos(std::clamp(a.row(2).dot(b.row(2)), -1.0, 1.0));
  return std::acos(std::clamp(((a.transpose() * b).trace() - 1.0) / 2.0, -1.0, 1.0));
}

Eigen::MatrixXd rows_of(DesignModel model, std::span<const Eigen::Matrix3d> r, double incl_rad) {
  Eigen::MatrixXd f(parameter_count(model), static_cast<Eigen::Index>(r.size()));
  for (std::size_t i = 0; i < r.size(); ++i) f.col(static_cast<Eigen::Index>(i)) = row_of(model, r[i], incl_rad);
  return f;
}

Square weighted_information(const Eigen::MatrixXd& f, const Eigen::VectorXd& w) {
  return f * w.asDiagonal() * f.transpose();
}

int rank_of(const Square& m) {
  if (!m.allFinite()) return 0;
  const Eigen::SelfAdjointEigenSolver<Square> es(m, Eigen::EigenvaluesOnly);
  const double hi = es.eigenvalues().maxCoeff();
  if (!(hi > 0.0)) return 0;
  int r = 0;
  for (Eigen::Index i = 0; i < es.eigenvalues().size(); ++i) r += es.eigenvalues()(i) > kSingularRatio * hi;
  return r;
}

bool is_singular(const Square& m) { return rank_of(m) < m.rows(); }

double log_det_spd(const Square& m) {
  const Chol llt(m);
  if (llt.info() != Eigen::Success) return -std::numeric_limits<double>::infinity();
  double s = 0.0;
  for (Eigen::Index i = 0; i < m.rows(); ++i) s += std::log(llt.matrixLLT()(i, i));
  return 2.0 * s;
}

// M^-1 zero-padded to 9 x 9, for d(x) = f^T M^-1 f and d(x, y) = f(x)^T M^-1 f(y) with
// the padded rows: fixed-size products, much faster than solves of dynamic size.
Mat9 padded_inverse(const Chol& llt) {
  const Eigen::Index p = llt.matrixLLT().rows();
  Mat9 inv = Mat9::Zero();
  inv.topLeftCorner(p, p) = llt.solve(Square::Identity(p, p));
  return inv;
}

double variance_at(DesignModel model, const Mat9& inv, const Eigen::Matrix3d& r, double incl_rad) {
  const Vec9 f = row9(model, r, incl_rad);
  return f.dot(inv * f);
}

// Pattern search for a local maximum of `value` near r: moves by rotations of `step`
// radians about the sensor axes (R exp([h e_k]x)) until the step, halved when no move
// gains, is below min_step.
template <class Value>
std::pair<Eigen::Matrix3d, double> climb(Eigen::Matrix3d r, double step, double min_step, const Value& value) {
  const double max_step = step;
  double v = value(r);
  while (step >= min_step) {
    bool moved = false;
    for (int k = 0; k < 3; ++k) {
      for (const double sign : {1.0, -1.0}) {
        const Eigen::Matrix3d q = r * Eigen::AngleAxisd(sign * step, Eigen::Vector3d::Unit(k)).toRotationMatrix();
        const double vq = value(q);
        // A gain must beat rounding: a rotation about a direction the value does not depend
        // on (about up, for the direction models) otherwise "gains" 1e-16 forever.
        if (vq > v + kMinGain * std::abs(v)) {
          r = q;
          v = vq;
          moved = true;
        }
      }
    }
    // Grow after a gain (a narrow ridge otherwise leaves a long walk in tiny steps),
    // shrink when no move gains.
    step = moved ? std::min(2.0 * step, max_step) : step / 2.0;
  }
  return {r, v};
}

// Local maxima of d from the kSeeds best separated grid points, best first.
std::vector<VarianceMaximum> variance_maxima(DesignModel model, const Chol& llt, const std::vector<Eigen::Matrix3d>& grid,
                                             const Eigen::MatrixXd& grid_rows, double incl_rad) {
  const Eigen::VectorXd d = llt.matrixL().solve(grid_rows).colwise().squaredNorm().transpose();
  std::vector<std::size_t> order(grid.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return d(static_cast<Eigen::Index>(a)) > d(static_cast<Eigen::Index>(b));
  });
  const double spacing = grid_spacing(model);
  std::vector<std::size_t> seeds;
  for (const std::size_t i : order) {
    if (static_cast<int>(seeds.size()) >= kSeeds) break;
    if (std::all_of(seeds.begin(), seeds.end(), [&](std::size_t s) {
          return point_distance(model, grid[i], grid[s]) >= kSeedSeparation * spacing;
        }))
      seeds.push_back(i);
  }
  const Mat9 inv = padded_inverse(llt);
  std::vector<VarianceMaximum> maxima;
  for (const std::size_t s : seeds) {
    const auto [r, v] = climb(grid[s], spacing / 2.0, kMinStepRad,
                              [&](const Eigen::Matrix3d& x) { return variance_at(model, inv, x, incl_rad); });
    maxima.push_back({v, r});
  }
  std::sort(maxima.begin(), maxima.end(),
            [](const VarianceMaximum& a, const VarianceMaximum& b) { return a.max_variance > b.max_variance; });
  return maxima;
}

// Candidate points of the optimum and their weights (summing to 1).
struct Candidates {
  std::vector<Eigen::Matrix3d> points;
  Eigen::MatrixXd rows;  // p x count
  Eigen::VectorXd w;
};

// One round of weights: the multiplicative algorithm with Harman-Pronzato removal on the
// grid (round 0), pairwise exchanges on the few candidates of the later rounds (they move
// weight between two candidates at once, where the multiplicative updates crawl).
void optimise_weights(Candidates& c, int p, bool on_grid, int& iterations) {
  const int cap = on_grid ? kGridIterations : kInnerIterations;
  for (int it = 0; it < cap; ++it) {
    const Chol llt(weighted_information(c.rows, c.w));
    if (llt.info() != Eigen::Success) return;
    const Eigen::VectorXd d = llt.matrixL().solve(c.rows).colwise().squaredNorm().transpose();
    Eigen::Index j = 0;
    const double eps = d.maxCoeff(&j) / p - 1.0;
    if (eps <= kInnerTolerance) return;
    ++iterations;
    if (!on_grid) {
      // Weight moves from the supported candidate k of least d to the candidate j of most d
      // by the step that maximises det M: moving a changes det M by the factor
      // (1 + a d_j)(1 - a d_k) + a^2 d_jk^2, a quadratic in a.
      Eigen::Index k = -1;
      for (Eigen::Index i = 0; i < d.size(); ++i)
        if (c.w(i) > 0.0 && (k < 0 || d(i) < d(k))) k = i;
      const double djk = llt.matrixL().solve(c.rows.col(j)).dot(llt.matrixL().solve(c.rows.col(k)));
      const double curvature = 2.0 * (d(j) * d(k) - djk * djk);
      double a = std::min(c.w(k), curvature > 0.0 ? (d(j) - d(k)) / curvature : c.w(k));
      // Never a step that leaves M (nearly) singular: the factor must stay well above 0.
      while (a > 0.0 && 1.0 + a * (d(j) - d(k)) - a * a * (d(j) * d(k) - djk * djk) < 0.5) a /= 2.0;
      c.w(j) += a;
      c.w(k) -= a;
      continue;
    }
    // Removal of the points that cannot support the optimum, then w_i <- w_i d_i / p (sum
    // w d = trace(M^-1 M) = p keeps the sum 1 before the removal).
    const double keep = p * (1.0 + eps / 2.0 - std::sqrt(eps * (4.0 + eps - 4.0 / p)) / 2.0);
    Eigen::Index kept = 0;
    for (Eigen::Index i = 0; i < c.rows.cols(); ++i) {
      if (d(i) < keep) continue;
      c.rows.col(kept) = c.rows.col(i);
      c.points[static_cast<std::size_t>(kept)] = c.points[static_cast<std::size_t>(i)];
      c.w(kept) = c.w(i) * d(i) / p;
      ++kept;
    }
    c.rows.conservativeResize(Eigen::NoChange, kept);
    c.points.resize(static_cast<std::size_t>(kept));
    c.w.conservativeResize(kept);
    c.w /= c.w.sum();
  }
}

// Between rounds. Candidates of little weight go; each other one moves to where it adds
// most to log det M with the rest fixed (Fedorov's exchange: moving x_i, weight w_i, to x
// multiplies det M by (1 + w_i d(x)) (1 - w_i d(x_i)) + w_i^2 d(x, x_i)^2, with d(x, y) =
// f(x)^T M^-1 f(y)); candidates that meet merge (their weights add up). A cluster of grid
// neighbours sharing the weight of one optimal point so becomes that point, which the
// weights alone, on fixed candidates, approach only very slowly. Then the domain's maxima
// where d exceeds p join with a small weight (a Fedorov-Wynn step).
Candidates consolidate(DesignModel model, const Candidates& c, const std::vector<VarianceMaximum>& maxima, int p,
                       double incl_rad) {
  Candidates next;
  std::vector<double> w;
  const double floor = kDropWeight * c.w.maxCoeff();
  for (Eigen::Index i = 0; i < c.w.size(); ++i) {
    if (c.w(i) < floor) continue;
    next.points.push_back(c.points[static_cast<std::size_t>(i)]);
    w.push_back(c.w(i));
  }
  next.rows = rows_of(model, next.points, incl_rad);
  next.w = Eigen::Map<const Eigen::VectorXd>(w.data(), static_cast<Eigen::Index>(w.size()));
  next.w /= next.w.sum();
  Square m = weighted_information(next.rows, next.w);
  for (std::size_t i = 0; i < next.points.size(); ++i) {
    const Eigen::Index ii = static_cast<Eigen::Index>(i);
    const Chol llt(m);
    if (llt.info() != Eigen::Success) break;
    const double wi = next.w(ii);
    const Mat9 inv = padded_inverse(llt);
    const Vec9 fi = row9(model, next.points[i], incl_rad), inv_fi = inv * fi;
    const double di = fi.dot(inv_fi);
    const auto gain = [&](const Eigen::Matrix3d& x) {
      const Vec9 fx = row9(model, x, incl_rad);
      const double dx = fx.dot(inv * fx), dxy = fx.dot(inv_fi);
      return (1.0 + wi * dx) * (1.0 - wi * di) + wi * wi * dxy * dxy;
    };
    next.points[i] = climb(next.points[i], grid_spacing(model) / 4.0, kMoveMinStepRad, gain).first;
    const Row before = next.rows.col(ii), after = row_of(model, next.points[i], incl_rad);
    m += wi * (after * after.transpose() - before * before.transpose());
    next.rows.col(ii) = after;
  }
  Candidates merged;
  w.clear();
  for (std::size_t i = 0; i < next.points.size(); ++i) {
    std::size_t k = 0;
    while (k < merged.points.size() && point_distance(model, merged.points[k], next.points[i]) >= kMergeDistanceRad) ++k;
    if (k < merged.points.size()) {
      w[k] += next.w(static_cast<Eigen::Index>(i));
    } else {
      merged.points.push_back(next.points[i]);
      w.push_back(next.w(static_cast<Eigen::Index>(i)));
    }
  }
  for (const VarianceMaximum& v : maxima) {
    if (v.max_variance <= p * (1.0 + kInnerTolerance)) continue;
    if (std::any_of(merged.points.begin(), merged.points.end(), [&](const Eigen::Matrix3d& q) {
          return point_distance(model, q, v.sensor_to_level) < kMergeDistanceRad;
        }))
      continue;
    merged.points.push_back(v.sensor_to_level);
    w.push_back(1.0 / static_cast<double>(c.w.size()));
  }
  merged.rows = rows_of(model, merged.points, incl_rad);
  merged.w = Eigen::Map<const Eigen::VectorXd>(w.data(), static_cast<Eigen::Index>(w.size()));
  merged.w /= merged.w.sum();
  return merged;
}

}  // namespace

std::string_view to_string(DesignModel m) {
  switch (m) {
    case DesignModel::accel6: return "accel6";
    case DesignModel::accel9: return "accel9";
    case DesignModel::mcal6: return "mcal6";
    case DesignModel::ellipsoid9: return "ellipsoid9";
    case DesignModel::ical6: return "ical6";
    case DesignModel::ical9: return "ical9";
  }
  return "?";
}

std::optional<DesignModel> parse_design_model(std::string_view name) {
  for (const DesignModel m : {DesignModel::accel6, DesignModel::accel9, DesignModel::mcal6, DesignModel::ellipsoid9,
                              DesignModel::ical6, DesignModel::ical9})
    if (name == to_string(m)) return m;
  return std::nullopt;
}

int parameter_count(DesignModel m) {
  switch (m) {
    case DesignModel::accel6:
    case DesignModel::mcal6:
    case DesignModel::ical6: return 6;
    case DesignModel::accel9:
    case DesignModel::ellipsoid9:
    case DesignModel::ical9: return 9;
  }
  return 0;
}

bool needs_heading(DesignModel m) { return m == DesignModel::ical6 || m == DesignModel::ical9; }

std::string_view to_string(DesignStatus s) {
  switch (s) {
    case DesignStatus::ok: return "ok";
    case DesignStatus::singular: return "singular";
    case DesignStatus::invalid_input: return "invalid_input";
    case DesignStatus::not_converged: return "not_converged";
  }
  return "?";
}

std::vector<Eigen::Vector3d> fibonacci_sphere(int n) {
  std::vector<Eigen::Vector3d> v;
  if (n <= 0) return v;
  v.reserve(static_cast<std::size_t>(n));
  const double golden_angle = std::numbers::pi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / n, r = std::sqrt(std::max(0.0, 1.0 - z * z)), lon = golden_angle * i;
    v.emplace_back(r * std::cos(lon), r * std::sin(lon), z);
  }
  return v;
}

Eigen::VectorXd regressor_row(DesignModel model, const Eigen::Matrix3d& r, double incl_rad) {
  return row_of(model, r, incl_rad);
}

InformationMatrix information_matrix(DesignModel model, std::span<const Pose> poses, const DesignOptions& options) {
  InformationMatrix im;
  if (poses.empty()) {
    im.message = "no poses";
    return im;
  }
  if (!inclination_ok(model, options, im.message)) return im;
  const int p = parameter_count(model);
  im.information = Eigen::MatrixXd::Zero(p, p);
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const Pose& pose = poses[i];
    if (!pose.up.allFinite() || !(pose.up.norm() > 0.0)) {
      im.message = "pose " + std::to_string(i + 1) + ": the up direction is zero or not finite";
      return im;
    }
    if (needs_heading(model) && !(pose.heading_deg && std::isfinite(*pose.heading_deg))) {
      im.message = std::string(to_string(model)) + " needs a heading for every pose: pose " + std::to_string(i + 1) +
                   " has none";
      return im;
    }
    const Row f = row_of(model, pose_rotation(pose), inclination_rad(options));
    im.information += f * f.transpose();
  }
  im.information /= static_cast<double>(poses.size());
  im.status = DesignStatus::ok;
  return im;
}

VarianceMaximum max_standardised_variance(DesignModel model, const Eigen::MatrixXd& information,
                                          const DesignOptions& options) {
  if (information.rows() != parameter_count(model) || information.cols() != parameter_count(model))
    return {std::numeric_limits<double>::infinity(), Eigen::Matrix3d::Identity()};
  const Chol llt{Square(information)};
  if (llt.info() != Eigen::Success || is_singular(Square(information)))
    return {std::numeric_limits<double>::infinity(), Eigen::Matrix3d::Identity()};
  const std::vector<Eigen::Matrix3d> grid = domain_grid(model);
  const double incl = inclination_rad(options);
  return variance_maxima(model, llt, grid, rows_of(model, grid, incl), incl).front();
}

OptimalDesign optimal_design(DesignModel model, const DesignOptions& options) {
  OptimalDesign od;
  const int p = parameter_count(model);
  od.p = p;
  if (!inclination_ok(model, options, od.message)) return od;
  const double incl = inclination_rad(options);
  const std::vector<Eigen::Matrix3d> grid = domain_grid(model);
  const Eigen::MatrixXd grid_rows = rows_of(model, grid, incl);

  Candidates c{grid, grid_rows, Eigen::VectorXd::Constant(grid_rows.cols(), 1.0 / static_cast<double>(grid.size()))};
  const Square uniform = weighted_information(c.rows, c.w);
  if (is_singular(uniform)) {
    // The uniform design over the grid spans every row the domain has: nothing does better.
    od.status = DesignStatus::singular;
    od.message = std::string(to_string(model)) + ": no design over the domain determines the parameters (rank " +
                 std::to_string(rank_of(uniform)) + " < " + std::to_string(p) + ")";
    return od;
  }
  Square m;
  bool converged = false;
  for (int round = 0; round < kRounds; ++round) {
    optimise_weights(c, p, round == 0, od.iterations);
    m = weighted_information(c.rows, c.w);
    const Chol llt(m);
    const std::vector<VarianceMaximum> maxima = variance_maxima(model, llt, grid, grid_rows, incl);
    od.max_variance = maxima.front().max_variance;
    if (od.max_variance <= p * (1.0 + kOptimumTolerance)) {
      converged = true;
      break;
    }
    c = consolidate(model, c, maxima, p, incl);
  }
  od.information = m;
  od.log_det_information = log_det_spd(m);
  od.det_information = std::exp(od.log_det_information);
  od.support_points = static_cast<int>((c.w.array() > 1e-4 / static_cast<double>(c.w.size())).count());
  if (!converged) {
    od.status = DesignStatus::not_converged;
    od.message = std::string(to_string(model)) + ": the optimum reached max d = " + std::to_string(od.max_variance) +
                 " (p = " + std::to_string(p) + ")";
    return od;
  }
  od.status = DesignStatus::ok;
  return od;
}

DesignEvaluation evaluate_design(DesignModel model, std::span<const Pose> poses, const DesignOptions& options) {
  return evaluate_design(model, poses, options, optimal_design(model, options));
}

DesignEvaluation evaluate_design(DesignModel model, std::span<const Pose> poses, const DesignOptions& options,
                                 const OptimalDesign& optimum) {
  DesignEvaluation e;
  e.p = parameter_count(model);
  e.n = static_cast<int>(poses.size());
  const InformationMatrix im = information_matrix(model, poses, options);
  if (im.status != DesignStatus::ok) {
    e.message = im.message;
    return e;
  }
  const Square m = im.information;
  if (is_singular(m)) {
    // Distinct poses: ups (direction models) or rotations more than 1e-6 rad apart.
    std::vector<Eigen::Matrix3d> distinct;
    for (const Pose& pose : poses) {
      const Eigen::Matrix3d r = pose_rotation(pose);
      if (std::none_of(distinct.begin(), distinct.end(),
                       [&](const Eigen::Matrix3d& q) { return point_distance(model, q, r) < 1e-6; }))
        distinct.push_back(r);
    }
    e.status = DesignStatus::singular;
    e.message = "singular design for " + std::string(to_string(model)) + ": " + std::to_string(e.n) + " poses, " +
                std::to_string(distinct.size()) + " distinct, information rank " + std::to_string(rank_of(m)) + " < " +
                std::to_string(e.p) + " parameters";
    return e;
  }
  if (optimum.status != DesignStatus::ok && optimum.status != DesignStatus::not_converged) {
    e.status = optimum.status;
    e.message = optimum.message;
    return e;
  }
  const double incl = inclination_rad(options);
  const Chol llt(m);
  const double log_det = log_det_spd(m);
  e.det_information = std::exp(log_det);
  e.d_efficiency = std::exp((log_det - optimum.log_det_information) / e.p);
  const std::vector<Eigen::Matrix3d> grid = domain_grid(model);
  e.g_efficiency = e.p / variance_maxima(model, llt, grid, rows_of(model, grid, incl), incl).front().max_variance;
  const Mat9 inv = padded_inverse(llt);
  for (const Pose& pose : poses) e.max_leverage = std::max(e.max_leverage, variance_at(model, inv, pose_rotation(pose), incl));
  e.status = optimum.status;
  e.message = optimum.status == DesignStatus::ok ? "" : optimum.message;
  return e;
}

HeadingSearch search_headings(DesignModel model, std::span<const Eigen::Vector3d> ups, const DesignOptions& options,
                              std::span<const double> start_deg, const HeadingSearchOptions& search) {
  HeadingSearch hs;
  if (!needs_heading(model)) {
    hs.message = std::string(to_string(model)) + " does not depend on the headings";
    return hs;
  }
  if (ups.empty() || (!start_deg.empty() && start_deg.size() != ups.size())) {
    hs.message = "no poses, or not one start heading per pose";
    return hs;
  }
  if (!(search.step_deg > 0.0 && search.step_deg <= 180.0)) {
    hs.message = "the heading step must be in (0, 180] deg";
    return hs;
  }
  if (!inclination_ok(model, options, hs.message)) return hs;
  const double incl = inclination_rad(options);
  const std::size_t n = ups.size();
  hs.headings_deg.assign(n, 0.0);
  if (!start_deg.empty()) std::copy(start_deg.begin(), start_deg.end(), hs.headings_deg.begin());
  const auto row = [&](std::size_t i, double h_deg) { return row_of(model, sensor_to_level(ups[i], h_deg * kRadPerDeg), incl); };
  Eigen::MatrixXd f(parameter_count(model), static_cast<Eigen::Index>(n));
  for (std::size_t i = 0; i < n; ++i) f.col(static_cast<Eigen::Index>(i)) = row(i, hs.headings_deg[i]);
  const auto criterion = [&]() { return log_det_spd(Square(f * f.transpose() / static_cast<double>(n))); };
  double best = criterion();
  const int steps = static_cast<int>(std::floor(360.0 / search.step_deg + 1e-9));
  while (hs.sweeps < search.max_sweeps) {
    ++hs.sweeps;
    bool changed = false;
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Index ii = static_cast<Eigen::Index>(i);
      double best_h = hs.headings_deg[i];
      for (int k = 0; k < steps; ++k) {
        const double h = k * search.step_deg;
        f.col(ii) = row(i, h);
        const double value = criterion();
        if (value > best + 1e-12 * std::max(1.0, std::abs(best))) {
          best = value;
          best_h = h;
        }
      }
      changed = changed || best_h != hs.headings_deg[i];
      hs.headings_deg[i] = best_h;
      f.col(ii) = row(i, best_h);
    }
    if (!changed) break;
  }
  hs.log_det_information = best;
  if (!std::isfinite(best)) {
    hs.status = DesignStatus::singular;
    hs.message = "no heading set found makes the information matrix regular";
    return hs;
  }
  hs.status = DesignStatus::ok;
  return hs;
}

}  // namespace physiod::calibration
