// Experimental design of the calibrations (model/calibration/design.h, pose_set.h): the
// D-optimal designs against closed forms (the moments of the uniform sphere, the octahedron,
// the Haar measure on SO(3) by an exact product quadrature), the acceptance figures
// (icosahedron: D = G = 1.000 for the 9-parameter model, D 0.737 and G 0.667 for the
// 6-parameter one, also derived here from the icosahedron's moments; octahedron optimal for
// the 6-parameter model), the equivalence theorem, random designs never beating the
// optimum, singular and invalid designs, the pose frames and descriptions, and the stored
// icosahedron headings (recomputed, and against all-zero and random headings).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "model/calibration/design.h"
#include "model/calibration/pose_set.h"
#include "tests/support/rng.h"

namespace physiod::calibration {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr std::array<DesignModel, 6> kModels = {DesignModel::accel6, DesignModel::accel9, DesignModel::mcal6,
                                                DesignModel::ellipsoid9, DesignModel::ical6, DesignModel::ical9};

// A unit vector uniform on the sphere (normalised Gaussian triple).
Eigen::Vector3d random_direction(test::Rng& rng) {
  return Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal()).normalized();
}

TEST(CalibrationDesign, IcosahedronVerticesAre63Point4DegFromTheirFiveNeighbours) {
  const std::vector<Eigen::Vector3d> v = icosahedron_directions();
  ASSERT_EQ(v.size(), 12u);
  const double neighbour_deg = std::acos(1.0 / std::sqrt(5.0)) / kDeg;  // 63.435 (METHOD.md: 63.4)
  for (std::size_t i = 0; i < v.size(); ++i) {
    EXPECT_NEAR(v[i].norm(), 1.0, 1e-15);
    int neighbours = 0;
    double nearest = 180.0;
    for (std::size_t j = 0; j < v.size(); ++j) {
      if (i == j) continue;
      const double a = std::acos(std::clamp(v[i].dot(v[j]), -1.0, 1.0)) / kDeg;
      nearest = std::min(nearest, a);
      neighbours += std::abs(a - neighbour_deg) < 1e-9;
    }
    EXPECT_EQ(neighbours, 5) << i;
    EXPECT_NEAR(nearest, 63.4, 0.05);
  }
}

// The uniform measure on the sphere is D-optimal for the 9-parameter model (the model is
// rotation invariant). Its moments: E[x^2] = 1/3, E[x^4] = 1/5, E[x^2 y^2] = 1/15, odd ones
// 0; so M* = blockdiag(A, (4/15) I3, (1/3) I3) with A = (2 I + J) / 15 on (x^2, y^2, z^2).
TEST(CalibrationDesign, NineParameterOptimumIsTheUniformSphere) {
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(9, 9);
  m.topLeftCorner(3, 3) = (2.0 * Eigen::Matrix3d::Identity() + Eigen::Matrix3d::Ones()) / 15.0;
  m.block(3, 3, 3, 3) = 4.0 / 15.0 * Eigen::Matrix3d::Identity();
  m.bottomRightCorner(3, 3) = Eigen::Matrix3d::Identity() / 3.0;
  const double log_det = std::log(m.determinant());
  EXPECT_NEAR(log_det, std::log(1280.0 / (3375.0 * 3375.0 * 27.0)), 1e-12);
  for (const DesignModel model : {DesignModel::accel9, DesignModel::ellipsoid9}) {
    const OptimalDesign od = optimal_design(model);
    ASSERT_EQ(od.status, DesignStatus::ok) << od.message;
    EXPECT_NEAR(od.log_det_information, log_det, 9 * 1e-6);
    EXPECT_LT((od.information - m).cwiseAbs().maxCoeff(), 1e-5);
    std::printf("[ measured ] %s: log det M* %.9f (closed form %.9f), max d %.7f, %d iterations\n",
                std::string(to_string(model)).c_str(), od.log_det_information, log_det, od.max_variance, od.iterations);
  }
}

// For the 6-parameter model the 6 axis poses are optimal (METHOD.md): M = I / 3 there
// (E[v_k^2] = E[v_k^4] = 1/3, every mixed moment 0), log det = -6 ln 3.
TEST(CalibrationDesign, SixParameterOptimumIsTheOctahedron) {
  for (const DesignModel model : {DesignModel::accel6, DesignModel::mcal6}) {
    const OptimalDesign od = optimal_design(model);
    ASSERT_EQ(od.status, DesignStatus::ok) << od.message;
    EXPECT_NEAR(od.log_det_information, -6.0 * std::log(3.0), 6 * 1e-6);
    // (log det is flat at its maximum: a 1e-6 tolerance on it leaves ~1e-3 on the entries.)
    EXPECT_LT((od.information - Eigen::MatrixXd::Identity(6, 6) / 3.0).cwiseAbs().maxCoeff(), 1e-3);
    std::printf("[ measured ] %s: log det M* %.9f (octahedron %.9f), max d %.7f, %d support points\n",
                std::string(to_string(model)).c_str(), od.log_det_information, -6.0 * std::log(3.0), od.max_variance,
                od.support_points);
  }
}

// ical9 is rotation invariant too (u, m -> Q u, Q m maps its rows linearly), so the Haar
// measure on SO(3) is D-optimal. Reference: the Haar integral of f f^T by a product rule in
// ZYZ Euler angles, exact here: f f^T is a polynomial of degree 4 in the entries of R,
// hence of degree <= 4 in cos(beta) after averaging over alpha and gamma (4-point
// Gauss-Legendre in cos(beta) is exact to degree 7; 8 equispaced alpha and gamma are exact
// to trigonometric degree 7).
TEST(CalibrationDesign, Ical9OptimumIsTheHaarMeasure) {
  const std::array<double, 4> x = {-0.8611363115940526, -0.3399810435848563, 0.3399810435848563, 0.8611363115940526};
  const std::array<double, 4> wx = {0.3478548451374538, 0.6521451548625461, 0.6521451548625461, 0.3478548451374538};
  for (const double incl_deg : {30.0, 60.0, 75.0}) {
    Eigen::MatrixXd m = Eigen::MatrixXd::Zero(9, 9);
    for (std::size_t b = 0; b < x.size(); ++b) {
      for (int a = 0; a < 8; ++a) {
        for (int c = 0; c < 8; ++c) {
          const Eigen::Matrix3d r = (Eigen::AngleAxisd(a * std::numbers::pi / 4.0, Eigen::Vector3d::UnitZ()) *
                                     Eigen::AngleAxisd(std::acos(x[b]), Eigen::Vector3d::UnitY()) *
                                     Eigen::AngleAxisd(c * std::numbers::pi / 4.0, Eigen::Vector3d::UnitZ()))
                                        .toRotationMatrix();
          const Eigen::VectorXd f = regressor_row(DesignModel::ical9, r, incl_deg * kDeg);
          m += wx[b] / 2.0 / 64.0 * f * f.transpose();
        }
      }
    }
    const OptimalDesign od = optimal_design(DesignModel::ical9, {incl_deg});
    ASSERT_EQ(od.status, DesignStatus::ok) << od.message;
    EXPECT_NEAR(od.log_det_information, std::log(m.determinant()), 9 * 1e-6) << incl_deg;
    EXPECT_LT((od.information - m).cwiseAbs().maxCoeff(), 1e-5) << incl_deg;
    std::printf("[ measured ] ical9 at I = %.0f deg: log det M* %.9f (Haar %.9f)\n", incl_deg, od.log_det_information,
                std::log(m.determinant()));
  }
}

// Kiefer-Wolfowitz: at the D-optimum max_x d(x) = p. Also times each optimum.
TEST(CalibrationDesign, EveryOptimumMeetsTheEquivalenceTheorem) {
  for (const DesignModel model : kModels) {
    const auto t0 = std::chrono::steady_clock::now();
    const OptimalDesign od = optimal_design(model);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ASSERT_EQ(od.status, DesignStatus::ok) << od.message;
    const int p = parameter_count(model);
    EXPECT_LE(od.max_variance, p * (1.0 + kOptimumTolerance));
    EXPECT_GE(od.max_variance, p * (1.0 - 1e-5));
    // Independently of the optimiser's own search: the maximum of d under M*.
    const VarianceMaximum v = max_standardised_variance(model, od.information, {});
    EXPECT_NEAR(v.max_variance, od.max_variance, 1e-9 * p);
    std::printf("[ measured ] %s: p %d, log det M* %.9f, max d %.8f, %d support points, %d updates, %.3f s\n",
                std::string(to_string(model)).c_str(), p, od.log_det_information, od.max_variance, od.support_points,
                od.iterations, seconds);
  }
}

// The acceptance figures, with the 6-parameter ones also derived from the
// icosahedron's moments (a spherical 5-design: those of the uniform sphere up to degree 4,
// odd ones 0): M = blockdiag(I/3, (2 I + J)/15), det ratio to I/3 is 27 * 20/3375 = 0.16, so
// D = 0.16^(1/6) = 0.7368; d(v) = 3 + 7.5 (sum v_k^4 - 1/5) peaks at the axes at 9: G = 6/9.
TEST(CalibrationDesign, IcosahedronAndOctahedronFigures) {
  const PoseSet ico = icosahedron_pose_set(), octa = octahedron_pose_set();
  for (const DesignModel model : {DesignModel::accel9, DesignModel::ellipsoid9}) {
    const DesignEvaluation e = evaluate_design(model, ico.poses);
    ASSERT_EQ(e.status, DesignStatus::ok) << e.message;
    EXPECT_EQ(e.p, 9);
    EXPECT_EQ(e.n, 12);
    EXPECT_NEAR(e.d_efficiency, 1.000, 5e-4);
    EXPECT_NEAR(e.g_efficiency, 1.000, 5e-4);
    EXPECT_NEAR(e.max_leverage, 9.0, 1e-9);
    std::printf("[ measured ] icosahedron / %s: D %.6f, G %.6f, max leverage %.6f, det M %.6g\n",
                std::string(to_string(model)).c_str(), e.d_efficiency, e.g_efficiency, e.max_leverage, e.det_information);
  }
  for (const DesignModel model : {DesignModel::accel6, DesignModel::mcal6}) {
    const DesignEvaluation e = evaluate_design(model, ico.poses);
    ASSERT_EQ(e.status, DesignStatus::ok) << e.message;
    EXPECT_NEAR(e.d_efficiency, 0.737, 5e-4);
    EXPECT_NEAR(e.d_efficiency, std::pow(0.16, 1.0 / 6.0), 1e-5);
    EXPECT_NEAR(e.g_efficiency, 0.667, 5e-4);
    EXPECT_NEAR(e.g_efficiency, 2.0 / 3.0, 1e-6);
    EXPECT_NEAR(e.max_leverage, 6.0, 1e-9);  // sum v_k^4 = 3/5 at every vertex: d = 3 + 7.5 (3/5 - 1/5)
    const DesignEvaluation o = evaluate_design(model, octa.poses);
    ASSERT_EQ(o.status, DesignStatus::ok) << o.message;
    EXPECT_NEAR(o.d_efficiency, 1.000, 5e-4);
    EXPECT_NEAR(o.g_efficiency, 1.000, 5e-4);
    std::printf("[ measured ] %s: icosahedron D %.6f G %.6f; octahedron D %.6f G %.6f\n",
                std::string(to_string(model)).c_str(), e.d_efficiency, e.g_efficiency, o.d_efficiency, o.g_efficiency);
  }
}

// No exact design of 12 random poses beats the optimum (D and G efficiency <= 1), seed 11.
TEST(CalibrationDesign, RandomDesignsNeverBeatTheOptimum) {
  test::Rng rng(11);
  for (const DesignModel model : kModels) {
    const OptimalDesign od = optimal_design(model);
    ASSERT_EQ(od.status, DesignStatus::ok) << od.message;
    double best_d = 0.0, best_g = 0.0;
    for (int k = 0; k < 30; ++k) {
      std::vector<Pose> poses;
      for (int i = 0; i < 12; ++i) poses.push_back({random_direction(rng), 360.0 * rng.uniform()});
      const DesignEvaluation e = evaluate_design(model, poses, {}, od);
      ASSERT_EQ(e.status, DesignStatus::ok) << e.message;
      EXPECT_LE(e.d_efficiency, 1.0 + 1e-6);
      EXPECT_LE(e.g_efficiency, 1.0 + 1e-6);
      best_d = std::max(best_d, e.d_efficiency);
      best_g = std::max(best_g, e.g_efficiency);
    }
    std::printf("[ measured ] %s: best of 30 random 12-pose designs D %.4f, G %.4f\n",
                std::string(to_string(model)).c_str(), best_d, best_g);
  }
}

TEST(CalibrationDesign, SingularAndInvalidDesignsGiveAStatusNotNaN) {
  const PoseSet octa = octahedron_pose_set();
  // 6 axis poses cannot determine the 9-parameter model (x^2 + y^2 + z^2 = 1 and no cross terms).
  DesignEvaluation e = evaluate_design(DesignModel::accel9, octa.poses);
  EXPECT_EQ(e.status, DesignStatus::singular);
  EXPECT_NE(e.message.find("rank"), std::string::npos) << e.message;
  EXPECT_TRUE(std::isfinite(e.d_efficiency) && std::isfinite(e.g_efficiency));
  // All alike.
  const std::vector<Pose> same(12, Pose{Eigen::Vector3d(0.3, -0.2, 0.9).normalized(), 10.0});
  e = evaluate_design(DesignModel::accel6, same);
  EXPECT_EQ(e.status, DesignStatus::singular);
  EXPECT_NE(e.message.find("1 distinct"), std::string::npos) << e.message;
  // Fewer poses than parameters.
  const std::vector<Pose> five(octa.poses.begin(), octa.poses.begin() + 5);
  EXPECT_EQ(evaluate_design(DesignModel::accel6, five).status, DesignStatus::singular);
  // An I-Calibration needs headings; a bad inclination; no poses.
  std::vector<Pose> no_heading = icosahedron_pose_set().poses;
  no_heading[3].heading_deg.reset();
  e = evaluate_design(DesignModel::ical9, no_heading);
  EXPECT_EQ(e.status, DesignStatus::invalid_input);
  EXPECT_NE(e.message.find("pose 4"), std::string::npos) << e.message;
  EXPECT_EQ(evaluate_design(DesignModel::accel9, no_heading).status, DesignStatus::ok);
  EXPECT_EQ(evaluate_design(DesignModel::ical6, octa.poses, {120.0}).status, DesignStatus::invalid_input);
  EXPECT_EQ(evaluate_design(DesignModel::ical6, octa.poses, {std::nan("")}).status, DesignStatus::invalid_input);
  EXPECT_EQ(evaluate_design(DesignModel::accel6, std::vector<Pose>{}).status, DesignStatus::invalid_input);
  // At the magnetic equator (I = 0) u . m = 0 for every pose and the I-Calibrations lose a
  // direction whatever the poses: the optimum itself is singular (METHOD.md: fall back).
  EXPECT_EQ(optimal_design(DesignModel::ical9, {0.0}).status, DesignStatus::singular);
  EXPECT_EQ(evaluate_design(DesignModel::ical9, icosahedron_pose_set().poses, {0.0}).status, DesignStatus::singular);
}

TEST(CalibrationDesign, PoseFramesAndHeadings) {
  const double incl = 60.0 * kDeg;
  test::Rng rng(3);
  std::vector<Pose> poses = icosahedron_pose_set().poses;
  for (const Pose& p : octahedron_pose_set().poses) poses.push_back(p);
  for (int i = 0; i < 20; ++i) poses.push_back({random_direction(rng), 360.0 * rng.uniform()});
  for (const Pose& pose : poses) {
    ASSERT_TRUE(pose.heading_deg);
    const Eigen::Matrix3d r = sensor_to_level(pose.up, *pose.heading_deg * kDeg);
    EXPECT_LT((r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_NEAR(r.determinant(), 1.0, 1e-12);
    EXPECT_LT((r.transpose() * Eigen::Vector3d::UnitZ() - pose.up).norm(), 1e-12);
    // The reference axis's horizontal projection points to the heading (east = sin, north = cos).
    const Eigen::Vector3d axis = r * Eigen::Vector3d::Unit(reference_axis(pose.up) == ReferenceAxis::x ? 0 : 1);
    EXPECT_NEAR(std::atan2(axis.x(), axis.y()), std::remainder(*pose.heading_deg * kDeg, 2.0 * std::numbers::pi), 1e-9);
    EXPECT_LE(std::abs(axis.z()), std::sin(kMaxReferenceElevationDeg * kDeg) + 1e-12);
    // The field in the sensor frame dips by I below the horizontal: u . m = -sin I.
    const Eigen::Vector3d m = field_direction_in_sensor(r, incl);
    EXPECT_NEAR(pose.up.dot(m), -std::sin(incl), 1e-12);
    // The heading read back from an accelerometer (any scale) and a field (any scale).
    const std::optional<double> h = heading_from_vectors(9.81 * pose.up, 48.0 * m);
    ASSERT_TRUE(h);
    EXPECT_NEAR(std::remainder(*h - *pose.heading_deg * kDeg, 2.0 * std::numbers::pi), 0.0, 1e-9);
  }
  // +x vertical: +y is the reference.
  EXPECT_EQ(reference_axis(Eigen::Vector3d::UnitX()), ReferenceAxis::y);
  EXPECT_EQ(reference_axis(Eigen::Vector3d(std::cos(60 * kDeg), 0.0, std::sin(60 * kDeg))), ReferenceAxis::x);
  // A vertical field names no north.
  EXPECT_FALSE(heading_from_vectors(Eigen::Vector3d::UnitZ(), -Eigen::Vector3d::UnitZ()));
  EXPECT_FALSE(heading_from_vectors(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitY()));
}

TEST(CalibrationDesign, PoseDescriptions) {
  EXPECT_EQ(describe_orientation(Eigen::Vector3d::UnitZ()), "-z face down; z axis 90 deg up, x axis level, y axis level");
  EXPECT_EQ(describe_orientation(-Eigen::Vector3d::UnitX()), "+x face down; x axis 90 deg down, y axis level, z axis level");
  // (0, 1, phi) / |.|: y is asin(1 / sqrt(1 + phi^2)) = 31.7 deg up, z 58.3 deg up.
  const Eigen::Vector3d v = Eigen::Vector3d(0.0, 1.0, std::numbers::phi).normalized();
  EXPECT_EQ(describe_orientation(v), "-z face down; z axis 58 deg up, y axis 32 deg up, x axis level");
  const std::string d = describe_pose({v, 205.0});
  EXPECT_NE(d.find("turn until the +x axis points 205 deg clockwise from magnetic north"), std::string::npos) << d;
  EXPECT_NE(describe_pose({Eigen::Vector3d::UnitX(), 90.0}).find("+y axis points 90 deg"), std::string::npos);
  EXPECT_EQ(describe_pose({v, std::nullopt}), describe_orientation(v));
}

TEST(CalibrationDesign, PoseSetFromNumbers) {
  const std::vector<Eigen::Vector3d> ups = {{0, 0, 2}, {3, 0, 0}, {0, -1, 0}};
  PoseSetBuild b = make_pose_set("file", ups);
  ASSERT_EQ(b.status, Status::ok) << b.message;
  ASSERT_EQ(b.set.poses.size(), 3u);
  EXPECT_NEAR(b.set.poses[0].up.z(), 1.0, 1e-15);
  EXPECT_NEAR(b.set.poses[1].up.x(), 1.0, 1e-15);
  EXPECT_FALSE(b.set.poses[2].heading_deg);
  const std::vector<double> headings = {0, 90, 180};
  b = make_pose_set("file", ups, headings);
  ASSERT_EQ(b.status, Status::ok);
  EXPECT_EQ(*b.set.poses[1].heading_deg, 90.0);
  EXPECT_EQ(make_pose_set("file", ups, std::vector<double>{1.0, 2.0}).status, Status::invalid_input);
  const std::vector<Eigen::Vector3d> zero = {{0, 0, 1}, {0, 0, 0}};
  b = make_pose_set("file", zero);
  EXPECT_EQ(b.status, Status::invalid_input);
  EXPECT_NE(b.message.find("pose 2"), std::string::npos) << b.message;
  EXPECT_EQ(make_pose_set("file", std::vector<Eigen::Vector3d>{}).status, Status::invalid_input);
  const std::vector<Eigen::Vector3d> nan = {{0, std::nan(""), 1}};
  EXPECT_EQ(make_pose_set("file", nan).status, Status::invalid_input);
}

// ical12's regressor (rows u_r m_c, then u_r; METHOD.md section 1) for a pose set at I.
Eigen::MatrixXd ical12_rows(const std::vector<Pose>& poses, double inclination_deg) {
  Eigen::MatrixXd x(static_cast<Eigen::Index>(poses.size()), 12);
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const Eigen::Matrix3d r = sensor_to_level(poses[i].up, poses[i].heading_deg.value_or(0.0) * kDeg);
    const Eigen::Vector3d m = field_direction_in_sensor(r, inclination_deg * kDeg), u = poses[i].up.normalized();
    int k = 0;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) x(static_cast<Eigen::Index>(i), k++) = u(a) * m(b);
    for (int a = 0; a < 3; ++a) x(static_cast<Eigen::Index>(i), k++) = u(a);
  }
  return x;
}

double condition(const Eigen::MatrixXd& x) {
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(x);
  return svd.singularValues()(0) / svd.singularValues()(svd.singularValues().size() - 1);
}

// The stored icosahedron headings (pose_set.cpp: chosen for ical12 and ical9 together) keep
// ical12 well-conditioned on 12 poses where the ical9-only optimum of the documented search
// leaves it nearly singular, for a small loss of ical9 D-efficiency; headings matter
// (METHOD.md: the ical9 D-efficiency spreads by 10 to 25 points over 100 random heading
// sets, seed 5).
TEST(CalibrationDesign, StoredIcosahedronHeadings) {
  const std::vector<Eigen::Vector3d> ups = icosahedron_directions();
  const HeadingSearch hs = search_headings(DesignModel::ical9, ups, {60.0});
  ASSERT_EQ(hs.status, DesignStatus::ok) << hs.message;
  const PoseSet stored = icosahedron_pose_set();
  std::vector<Pose> ical9_only;
  for (std::size_t i = 0; i < ups.size(); ++i) ical9_only.push_back({ups[i], hs.headings_deg[i]});

  const OptimalDesign od = optimal_design(DesignModel::ical9, {60.0});
  ASSERT_EQ(od.status, DesignStatus::ok);
  const auto efficiency = [&](const std::vector<double>& h) {
    std::vector<Pose> poses;
    for (std::size_t i = 0; i < ups.size(); ++i) poses.push_back({ups[i], h[i]});
    return evaluate_design(DesignModel::ical9, poses, {60.0}, od);
  };
  const DesignEvaluation best = evaluate_design(DesignModel::ical9, stored.poses, {60.0}, od);
  const DesignEvaluation only9 = evaluate_design(DesignModel::ical9, ical9_only, {60.0}, od);
  const DesignEvaluation zeros = efficiency(std::vector<double>(12, 0.0));
  test::Rng rng(5);
  std::vector<double> d;
  for (int k = 0; k < 100; ++k) {
    std::vector<double> h(12);
    for (double& x : h) x = 360.0 * rng.uniform();
    d.push_back(efficiency(h).d_efficiency);
  }
  std::sort(d.begin(), d.end());
  const double median = (d[49] + d[50]) / 2.0;
  const double cond_stored = condition(ical12_rows(stored.poses, 60.0)), cond_only9 = condition(ical12_rows(ical9_only, 60.0));
  EXPECT_GE(only9.d_efficiency, d.back());  // the search beats every random set for ical9
  EXPECT_GE(best.d_efficiency, 0.85);
  EXPECT_GE(best.d_efficiency, d.front());
  EXPECT_LT(cond_stored, 10.0);
  EXPECT_GT(cond_only9, 100.0 * cond_stored);
  for (const double incl : {20.0, 40.0, 75.0}) EXPECT_LT(condition(ical12_rows(stored.poses, incl)), 10.0) << incl;
  EXPECT_GT(d.back() - d.front(), 0.05);
  std::printf("[ measured ] ical9 at I = 60 deg: stored headings D %.4f G %.4f; ical9-only search D %.4f (%d sweeps); "
              "all 0: D %.4f; 100 random: min %.4f, quartiles %.4f / %.4f / %.4f, max %.4f (spread %.1f points)\n",
              best.d_efficiency, best.g_efficiency, only9.d_efficiency, hs.sweeps, zeros.d_efficiency, d.front(), d[24],
              median, d[74], d.back(), 100.0 * (d.back() - d.front()));
  std::printf("[ measured ] ical12 condition number on the 12 poses at I = 60 deg: stored headings %.2f, ical9-only %.3g\n",
              cond_stored, cond_only9);
}

}  // namespace
}  // namespace physiod::calibration
