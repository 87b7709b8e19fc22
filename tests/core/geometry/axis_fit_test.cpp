// The joint axis fit on synthetic board-corner trajectories about a known axis. The bound comes
// from the noise: the predicted covariance σ²·(JᵀJ)⁻¹ of the maximum-likelihood fit, with J the
// Jacobian of the point-to-circle residuals at the TRUE parameters (line on its manifold, radii,
// heights); every estimated parameter must be within 4 predicted standard errors of the truth.
#include <catch2/catch.hpp>

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include "core/common/error.hpp"
#include "core/geometry/axis_fit.hpp"
#include "core/geometry/axis_line_tangent.hpp"
#include "core/geometry/circle_fit.hpp"
#include "tests/core/geometry/test_random.hpp"

using omni::AxisLine;
using omni::test::deg;
using omni::test::uniform;
using Trajectories = std::vector<std::vector<Eigen::Vector3d>>;

namespace {

struct Scene {
  AxisLine axis;
  std::vector<double> radii, heights;
  std::vector<double> angles;
};

Scene make_scene(int corners, double span_rad, int steps) {
  Scene s;
  s.axis = AxisLine::make(omni::test::random_unit(), omni::test::gauss3(0.3));
  for (int j = 0; j < corners; ++j) {
    s.radii.push_back(uniform(0.03, 0.15));
    s.heights.push_back(uniform(-0.05, 0.05));
  }
  for (int i = 0; i < steps; ++i) s.angles.push_back(span_rad * i / (steps - 1));
  return s;
}

Trajectories sample(const Scene& s, double sigma) {
  const Eigen::Vector3d u = s.axis.direction.unitOrthogonal();
  Trajectories out;
  for (size_t j = 0; j < s.radii.size(); ++j) {
    // Each corner starts at its own phase; points listed in increasing angle (positive turn).
    const double phase = 0.7 * static_cast<double>(j);
    const Eigen::Vector3d start = s.axis.point + s.heights[j] * s.axis.direction +
                                  s.radii[j] * omni::rotation_about(s.axis.direction, phase) * u;
    std::vector<Eigen::Vector3d> traj;
    for (double a : s.angles) traj.push_back(s.axis.motion(a) * start + omni::test::gauss3(sigma));
    out.push_back(traj);
  }
  return out;
}

// Residuals of the fit's model (see axis_fit.hpp) for parameters x = (δ line [4], r_j, h_j) about
// the true line, evaluated on noise-free points.
Eigen::VectorXd residuals(const Scene& s, const Trajectories& clean, const Eigen::VectorXd& x) {
  const AxisLine l = s.axis.plus(x.head<4>());
  const size_t k = s.radii.size();
  Eigen::VectorXd r(static_cast<Eigen::Index>(2 * k * s.angles.size()));
  Eigen::Index row = 0;
  for (size_t j = 0; j < k; ++j) {
    for (const auto& p : clean[j]) {
      const Eigen::Vector3d d = p - l.point;
      const double axial = d.dot(l.direction);
      r[row++] = (d - axial * l.direction).norm() - x[static_cast<Eigen::Index>(4 + j)];
      r[row++] = axial - x[static_cast<Eigen::Index>(4 + k + j)];
    }
  }
  return r;
}

Eigen::MatrixXd predicted_covariance(const Scene& s, double sigma) {
  const Trajectories clean = sample(s, 0.0);
  const size_t k = s.radii.size();
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(4 + 2 * k));
  for (size_t j = 0; j < k; ++j) {
    x0[static_cast<Eigen::Index>(4 + j)] = s.radii[j];
    x0[static_cast<Eigen::Index>(4 + k + j)] = s.heights[j];
  }
  Eigen::MatrixXd jac(residuals(s, clean, x0).size(), x0.size());
  const double h = 1e-7;
  for (Eigen::Index c = 0; c < x0.size(); ++c) {
    Eigen::VectorXd xp = x0, xm = x0;
    xp[c] += h;
    xm[c] -= h;
    jac.col(c) = (residuals(s, clean, xp) - residuals(s, clean, xm)) / (2 * h);
  }
  return sigma * sigma * (jac.transpose() * jac).inverse();
}

// |error| / predicted SE, parameter by parameter.
Eigen::VectorXd z_scores(const Scene& s, const omni::AxisFit& fit, const Eigen::MatrixXd& cov) {
  const size_t k = s.radii.size();
  Eigen::VectorXd err(cov.rows());
  err.head<4>() = omni::axis_line_minus(fit.axis, s.axis);
  for (size_t j = 0; j < k; ++j) {
    err[static_cast<Eigen::Index>(4 + j)] = fit.radii_m[j] - s.radii[j];
    err[static_cast<Eigen::Index>(4 + k + j)] = fit.heights_m[j] - s.heights[j];
  }
  return (err.array() / cov.diagonal().array().sqrt()).abs();
}

}  // namespace

TEST_CASE("joint axis fit is exact on noise-free trajectories", "[axis_fit]") {
  const Scene s = make_scene(4, deg(90), 20);
  const omni::AxisFit fit = omni::fit_axis_to_trajectories(sample(s, 0.0));
  CHECK(omni::axis_line_minus(fit.axis, s.axis).norm() < 1e-9);
  CHECK(fit.rms_m < 1e-10);
}

TEST_CASE("joint axis fit: full turn in 1° steps, within 4 predicted standard errors",
          "[axis_fit]") {
  const double sigma = 1e-4;  // 0.1 mm per corner position
  for (int trial = 0; trial < 5; ++trial) {
    const Scene s = make_scene(6, deg(359), 360);
    const Eigen::MatrixXd cov = predicted_covariance(s, sigma);
    const omni::AxisFit fit = omni::fit_axis_to_trajectories(sample(s, sigma));
    CHECK(fit.axis.direction.dot(s.axis.direction) > 0.99);  // orientation follows the turn
    const Eigen::VectorXd z = z_scores(s, fit, cov);
    INFO("z-scores " << z.transpose());
    CHECK(z.maxCoeff() < 4);
    // RMS of the 3D point-to-circle distance: two residual components of variance σ² each.
    CHECK(fit.rms_m == Approx(sigma * std::sqrt(2.0)).epsilon(0.1));
  }
}

TEST_CASE("joint axis fit: 40° arcs from the seed-style start and from a given line",
          "[axis_fit]") {
  const double sigma = 5e-5;
  for (int trial = 0; trial < 5; ++trial) {
    const Scene s = make_scene(8, deg(40), 41);
    const Eigen::MatrixXd cov = predicted_covariance(s, sigma);
    const Trajectories data = sample(s, sigma);
    const omni::AxisFit fit = omni::fit_axis_to_trajectories(data);
    const Eigen::VectorXd z = z_scores(s, fit, cov);
    INFO("z-scores " << z.transpose());
    CHECK(z.maxCoeff() < 4);
    // A rough start (2° and 5 mm off) converges to the same minimum.
    const AxisLine rough = s.axis.plus(Eigen::Vector4d(deg(2), -deg(1), 0.005, -0.003));
    const omni::AxisFit fit2 = omni::fit_axis_to_trajectories(data, &rough);
    CHECK(omni::axis_line_minus(fit2.axis, fit.axis).norm() < 1e-8);
  }
}

TEST_CASE("joint axis fit beats the seed's per-corner circle centres on short arcs", "[axis_fit]") {
  // The seed takes one corner's Kåsa circle centre as O and its PCA normal as N. On 40° arcs that
  // is far worse than one line fitted to all corners; compare the direction errors to the truth.
  const double sigma = 5e-5;
  double seed_err = 0, joint_err = 0;
  for (int trial = 0; trial < 5; ++trial) {
    const Scene s = make_scene(8, deg(40), 41);
    const Trajectories data = sample(s, sigma);
    const omni::Circle3 c = omni::fit_circle_3d(data[0], omni::CircleMethod::Kasa);
    seed_err += std::acos(std::min(1.0, c.normal.dot(s.axis.direction)));
    const omni::AxisFit fit = omni::fit_axis_to_trajectories(data);
    joint_err += std::acos(std::min(1.0, fit.axis.direction.dot(s.axis.direction)));
  }
  CHECK(joint_err < seed_err / 2);
}

TEST_CASE("joint axis fit rejects bad input with a message naming it", "[axis_fit][errors]") {
  using V3 = Eigen::Vector3d;
  CHECK_THROWS_WITH(omni::fit_axis_to_trajectories({}), Catch::Contains("no trajectories"));
  const std::vector<V3> good{V3(1, 0, 0), V3(0, 1, 0), V3(-1, 0, 0), V3(0, -1, 0)};
  CHECK_THROWS_WITH(omni::fit_axis_to_trajectories({good, {V3(1, 0, 0), V3(0, 1, 0)}}),
                    Catch::Contains("trajectory 1: needs at least 3 points, got 2"));
  CHECK_THROWS_WITH(omni::fit_axis_to_trajectories({good, {V3(0, 0, 0), V3(1, 1, 0), V3(2, 2, 0)}}),
                    Catch::Contains("collinear"));
  CHECK_THROWS_WITH(omni::fit_axis_to_trajectories({{V3(1, 0, 0), V3(0, NAN, 0), V3(-1, 0, 0)}}),
                    Catch::Contains("point 1 is not finite"));
  AxisLine zero;
  zero.direction = V3::Zero();
  CHECK_THROWS_WITH(omni::fit_axis_to_trajectories({good}, &zero),
                    Catch::Contains("zero direction"));
}

TEST_CASE("joint axis fit: predicted standard errors match the Monte Carlo spread",
          "[axis_fit][monte_carlo]") {
  // Same scene, fresh noise each time; the sample standard deviation of each line parameter (in
  // the true line's tangent coordinates) against σ²·(JᵀJ)⁻¹, within 4 of its relative SE 1/√(2M).
  const double sigma = 1e-4;
  const int trials = 150;
  const Scene s = make_scene(4, deg(120), 40);
  const Eigen::MatrixXd cov = predicted_covariance(s, sigma);
  Eigen::Vector4d sum = Eigen::Vector4d::Zero(), sum2 = Eigen::Vector4d::Zero();
  for (int t = 0; t < trials; ++t) {
    const omni::AxisFit fit = omni::fit_axis_to_trajectories(sample(s, sigma));
    const Eigen::Vector4d e = omni::axis_line_minus(fit.axis, s.axis);
    sum += e;
    sum2 += e.cwiseProduct(e);
  }
  const Eigen::Vector4d mean = sum / trials;
  const Eigen::Vector4d sd = (sum2 / trials - mean.cwiseProduct(mean)).cwiseSqrt();
  const double tolerance = 4.0 / std::sqrt(2.0 * trials);
  for (int k = 0; k < 4; ++k) {
    INFO("line parameter " << k << ": Monte Carlo sd " << sd[k] << ", predicted "
                           << std::sqrt(cov(k, k)));
    CHECK(sd[k] / std::sqrt(cov(k, k)) == Approx(1.0).margin(tolerance));
  }
}
