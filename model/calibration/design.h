// Experimental design for the static sensor calibrations (METHOD.md section 1,
// "Experimental design"; seed 2.2.2 and 3.3.1): how much a set of poses tells each
// calibration model, as D- and G-efficiency against the optimal approximate design.
//
// Models and their regressor rows, linearised at the nominal point G = I, o = 0 with unit
// vectors (the information of a design does not depend on the data there, only on the
// poses; poses and frames as in pose_set.h):
//   accel6, mcal6      f = [v_x v_y v_z v_x^2 v_y^2 v_z^2]          (seed Algorithm 1, eq. 3.6)
//   accel9, ellipsoid9 f = [v_x^2 v_y^2 v_z^2 2v_xv_y 2v_xv_z 2v_yv_z v_x v_y v_z]
//   ical6              f = [u_x, u_x m_x, u_y, u_y m_y, u_z, u_z m_z]  (eq. 3.17)
//   ical9              f = [u_x m_x, u_x, u_y m_y, u_y, u_z m_z, u_z,
//                           u_x m_y + u_y m_x, u_x m_z + u_z m_x, u_y m_z + u_z m_y]
// For the direction (magnitude) models v is the pose's up direction u in the sensor frame
// (what the accelerometer reads at rest; -u, the gravity direction, gives the same
// figures: f(-v) is f(v) times a diagonal of signs). The I-Calibration rows need the unit
// field direction m = R^T (0, cos I, -sin I) too, so a pose needs its heading and the
// options an inclination.
//
// Figures, for n poses with rows f_i and p parameters:
//   information M = (1/n) sum f_i f_i^T
//   standardised variance d(x) = f(x)^T M^-1 f(x)   (the hat-matrix diagonal is d / n)
//   D-efficiency (det M / det M*)^(1/p),  G-efficiency p / max_x d(x),
//   max leverage max_i d(x_i) (= n times the largest hat-matrix entry; = p for a saturated
//   or a G-optimal design),
// where M* is the D-optimal approximate design over the whole domain: the unit sphere for
// the direction models, SO(3) for the I-Calibrations. By the Kiefer-Wolfowitz equivalence
// theorem the D-optimum is also G-optimal, max_x d(x) = p (Kiefer and Wolfowitz 1960, "The
// equivalence of two extremum problems", Canadian J. Math. 12).
//
// M* is computed on call, deterministically: the multiplicative algorithm w_i <- w_i d_i / p
// (Silvey, Titterington and Torsney 1978, Commun. Statist. A7) on a candidate grid (a
// spherical Fibonacci grid of kSphereGridPoints up directions; for SO(3), kSo3GridUps up
// directions x kSo3GridHeadings headings), with the removal of candidates that cannot
// support the optimum (Harman and Pronzato 2007, "Improvements on removing non-optimal
// support points in D-optimum design algorithms", Statist. Probab. Lett. 77: a point with
// d(x) < p (1 + e/2 - sqrt(e (4 + e - 4/p)) / 2), e = max d / p - 1, can go), alternated
// with a search of the whole domain for the maximum of d (the grid, then a local pattern
// search from the best grid points): points off the grid where d > p join the candidates
// (a Fedorov-Wynn step), until max_x d(x) <= p (1 + kOptimumTolerance) over the domain.
// Between rounds the candidates move to where they add most to log det M (Fedorov's
// exchange) and those that meet merge, so that an optimum on a few points (the octahedron)
// is found off the grid. The computed M* is then within (1 + kOptimumTolerance) of the
// optimum in D-efficiency, and an optimal design reads up to 1.000001.
//
// Pure: Eigen and the standard library; every function computes on call (no caches).
#pragma once

#include <Eigen/Dense>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "model/calibration/pose_set.h"

namespace physiod::calibration {

enum class DesignModel { accel6, accel9, mcal6, ellipsoid9, ical6, ical9 };
std::string_view to_string(DesignModel m);  // "accel6", ...
std::optional<DesignModel> parse_design_model(std::string_view name);
int parameter_count(DesignModel m);  // 6 or 9
bool needs_heading(DesignModel m);   // the I-Calibration models

// Grids and tolerance of the optimum and of the search for max d (see above).
inline constexpr int kSphereGridPoints = 2000;  // ~4.5 deg between neighbours
inline constexpr int kSo3GridUps = 400;         // ~10 deg between neighbouring up directions
inline constexpr int kSo3GridHeadings = 12;     // every 30 deg; d is a trigonometric polynomial of degree 2 in the heading
inline constexpr double kOptimumTolerance = 1e-6;

struct DesignOptions {
  double inclination_deg = 60.0;  // the I-Calibration models only
};

enum class DesignStatus {
  ok,
  singular,       // the information matrix is singular: the poses cannot determine the parameters
  invalid_input,  // no poses, a pose without a heading for an I-Calibration, a bad inclination
  not_converged,  // the optimum did not reach the tolerance (the figures are approximate)
};
std::string_view to_string(DesignStatus s);

// n points of the spherical Fibonacci grid: z_i = 1 - (2 i + 1) / n, longitude i times the
// golden angle pi (3 - sqrt 5).
std::vector<Eigen::Vector3d> fibonacci_sphere(int n);

// The regressor row of `model` at the pose with rotation R (sensor to level, pose_set.h).
Eigen::VectorXd regressor_row(DesignModel model, const Eigen::Matrix3d& sensor_to_level, double inclination_rad);

struct InformationMatrix {
  DesignStatus status = DesignStatus::invalid_input;  // ok or invalid_input (a singular M is still returned)
  std::string message;
  Eigen::MatrixXd information;  // (1/n) sum f f^T, p x p
};
InformationMatrix information_matrix(DesignModel model, std::span<const Pose> poses, const DesignOptions& options);

// The maximum over the domain of d(x) = f(x)^T M^-1 f(x) for a positive definite M: the
// grid, then a pattern search from the best grid points (right to ~1e-9 relative). M not
// positive definite: max_variance is +infinity.
struct VarianceMaximum {
  double max_variance = 0.0;
  Eigen::Matrix3d sensor_to_level = Eigen::Matrix3d::Identity();  // where it is reached
};
VarianceMaximum max_standardised_variance(DesignModel model, const Eigen::MatrixXd& information,
                                          const DesignOptions& options);

struct OptimalDesign {
  DesignStatus status = DesignStatus::invalid_input;
  std::string message;
  int p = 0;
  Eigen::MatrixXd information;        // M*
  double log_det_information = 0.0;   // log det M*
  double det_information = 0.0;
  double max_variance = 0.0;          // max_x d(x) under M*: p (1 + at most kOptimumTolerance)
  int support_points = 0;             // candidates left with weight above 1e-4 / (their count)
  int iterations = 0;                 // multiplicative updates, all rounds
};
OptimalDesign optimal_design(DesignModel model, const DesignOptions& options = {});

struct DesignEvaluation {
  double d_efficiency = 0.0;
  double g_efficiency = 0.0;
  double max_leverage = 0.0;  // max over the poses of d(x_i)
  int p = 0;
  int n = 0;
  double det_information = 0.0;  // det M of the design, M = (1/n) sum f f^T
  DesignStatus status = DesignStatus::invalid_input;
  std::string message;
};
// Computes the optimum first (optimal_design); the second form reuses one.
DesignEvaluation evaluate_design(DesignModel model, std::span<const Pose> poses, const DesignOptions& options = {});
DesignEvaluation evaluate_design(DesignModel model, std::span<const Pose> poses, const DesignOptions& options,
                                 const OptimalDesign& optimum);

// Headings that maximise the D-criterion of an I-Calibration model for fixed up directions:
// coordinate descent on log det M over headings on a step_deg grid, from `start_deg` (all
// 0 when empty), the poses swept in order, each set to the best grid heading (a change
// needs a gain above 1e-12), until a sweep changes nothing or max_sweeps.
struct HeadingSearchOptions {
  double step_deg = 5.0;
  int max_sweeps = 50;
};
struct HeadingSearch {
  DesignStatus status = DesignStatus::invalid_input;
  std::string message;
  std::vector<double> headings_deg;
  double log_det_information = 0.0;  // of (1/n) sum f f^T at the result
  int sweeps = 0;
};
HeadingSearch search_headings(DesignModel model, std::span<const Eigen::Vector3d> ups, const DesignOptions& options,
                              std::span<const double> start_deg = {}, const HeadingSearchOptions& search = {});

}  // namespace physiod::calibration
