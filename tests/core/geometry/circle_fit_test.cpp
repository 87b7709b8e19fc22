// Circle fits on noisy synthetic arcs. Bounds come from the noise: the predicted covariance of the
// maximum-likelihood (geometric) fit at the TRUE circle, σ²·(JᵀJ)⁻¹ with J the Jacobian of the
// orthogonal distances w.r.t. (cx, cy, r); a fit passes if its error is within 4 predicted standard
// errors. On a 30° arc Kåsa's fit (the seed's eq. 9) is biased beyond that; the geometric fit is
// not.
#include <catch2/catch.hpp>

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include "core/common/error.hpp"
#include "core/geometry/circle_fit.hpp"
#include "tests/core/geometry/test_random.hpp"

using omni::Circle2;
using omni::CircleMethod;
using omni::test::deg;
using omni::test::gauss;
using omni::test::uniform;

namespace {

struct Arc {
  Eigen::Vector2d center;
  double radius;
  std::vector<double> angles;
};

Arc make_arc(const Eigen::Vector2d& c, double r, double start, double span, int n) {
  Arc a{c, r, {}};
  for (int i = 0; i < n; ++i) a.angles.push_back(start + span * i / (n - 1));
  return a;
}

std::vector<Eigen::Vector2d> sample(const Arc& a, double sigma) {
  std::vector<Eigen::Vector2d> pts;
  for (double t : a.angles) {
    pts.push_back(a.center + a.radius * Eigen::Vector2d(std::cos(t), std::sin(t)) +
                  omni::test::gauss2(sigma));
  }
  return pts;
}

// Predicted covariance of (cx, cy, r) for the geometric fit: σ²·(JᵀJ)⁻¹ at the true circle.
Eigen::Matrix3d predicted_covariance(const Arc& a, double sigma) {
  Eigen::Matrix3d jtj = Eigen::Matrix3d::Zero();
  for (double t : a.angles) {
    const Eigen::Vector3d j(-std::cos(t), -std::sin(t), -1.0);
    jtj += j * j.transpose();
  }
  return sigma * sigma * jtj.inverse();
}

Eigen::Vector3d error_of(const Circle2& fit, const Arc& a) {
  return Eigen::Vector3d(fit.center.x() - a.center.x(), fit.center.y() - a.center.y(),
                         fit.radius - a.radius);
}

// Largest |error_k| / predicted SE_k.
double worst_z(const Eigen::Vector3d& err, const Eigen::Matrix3d& cov) {
  return (err.array() / cov.diagonal().array().sqrt()).abs().maxCoeff();
}

}  // namespace

TEST_CASE("circle fits are exact on noise-free points", "[circle_fit]") {
  const Arc a = make_arc({0.3, -0.2}, 0.15, 0.4, deg(60), 12);
  const auto pts = sample(a, 0.0);
  for (const Circle2& fit : {omni::fit_circle_kasa(pts), omni::fit_circle_geometric(pts)}) {
    CHECK(error_of(fit, a).norm() < 1e-12);
    CHECK(fit.rms < 1e-12);
  }
}

TEST_CASE("full circle: both fits within 4 predicted standard errors", "[circle_fit]") {
  const double sigma = 1e-4;  // 0.1 mm on a 200 mm circle
  for (int trial = 0; trial < 20; ++trial) {
    const Arc a =
        make_arc({uniform(-1, 1), uniform(-1, 1)}, uniform(0.05, 0.3), uniform(0, 6), deg(350), 72);
    const Eigen::Matrix3d cov = predicted_covariance(a, sigma);
    const auto pts = sample(a, sigma);
    const Circle2 kasa = omni::fit_circle_kasa(pts);
    const Circle2 geo = omni::fit_circle_geometric(pts);
    CHECK(worst_z(error_of(kasa, a), cov) < 4);
    CHECK(worst_z(error_of(geo, a), cov) < 4);
    // The residual RMS estimates σ (N − 3 degrees of freedom): within ±25% for N = 72.
    CHECK(geo.rms == Approx(sigma).epsilon(0.25));
  }
}

TEST_CASE("30° arc: Kåsa is biased beyond the noise bound, the geometric fit is not",
          "[circle_fit]") {
  // Average over many independent arcs: the mean error's predicted SE is SE/√trials, while a bias
  // does not shrink. Kåsa shrinks the radius on short arcs (its cost weights points by r_i²).
  // σ/r = 0.25%: small enough that the geometric fit's own O(σ²/r) bias stays far below the bound.
  const double sigma = 5e-4;
  const int trials = 400;
  const Arc a = make_arc({0.0, 0.0}, 0.2, deg(10), deg(30), 60);
  const Eigen::Matrix3d cov = predicted_covariance(a, sigma);
  Eigen::Vector3d mean_kasa = Eigen::Vector3d::Zero(), mean_geo = Eigen::Vector3d::Zero();
  for (int t = 0; t < trials; ++t) {
    const auto pts = sample(a, sigma);
    mean_kasa += error_of(omni::fit_circle_kasa(pts), a) / trials;
    mean_geo += error_of(omni::fit_circle_geometric(pts), a) / trials;
  }
  const Eigen::Matrix3d cov_mean = cov / trials;
  INFO("radius SE of one fit " << std::sqrt(cov(2, 2)) << " m; mean Kåsa radius error "
                               << mean_kasa[2] << " m, mean geometric " << mean_geo[2] << " m");
  CHECK(worst_z(mean_geo, cov_mean) < 4);
  CHECK(worst_z(mean_kasa, cov_mean) > 4);
  CHECK(mean_kasa[2] < -4 * std::sqrt(cov_mean(2, 2)));  // biased towards a smaller circle
}

TEST_CASE("geometric fit accepts a starting circle", "[circle_fit]") {
  const Arc a = make_arc({1.0, 2.0}, 0.5, 0.0, deg(90), 30);
  const auto pts = sample(a, 1e-4);
  const Circle2 start{Eigen::Vector2d(1.1, 1.9), 0.45, 0.0};
  const Circle2 fit = omni::fit_circle_geometric(pts, &start);
  CHECK(worst_z(error_of(fit, a), predicted_covariance(a, 1e-4)) < 4);
}

TEST_CASE("3D circle the seed's way recovers centre, normal and radius", "[circle_fit]") {
  const double sigma = 1e-4;
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Vector3d normal = omni::test::random_unit();
    const Eigen::Vector3d center = omni::test::gauss3(0.5);
    const double radius = uniform(0.05, 0.3);
    const Eigen::Vector3d u = normal.unitOrthogonal(), v = normal.cross(u);
    const Arc a = make_arc({0, 0}, radius, uniform(0, 6), deg(300), 60);
    std::vector<Eigen::Vector3d> pts;
    for (double t : a.angles) {
      pts.push_back(center + radius * (std::cos(t) * u + std::sin(t) * v) +
                    omni::test::gauss3(sigma));
    }
    for (CircleMethod method : {CircleMethod::Kasa, CircleMethod::Geometric}) {
      const omni::Circle3 c = omni::fit_circle_3d(pts, method);
      // Orientation follows the order of the points (counter-clockwise about `normal`).
      CHECK(c.normal.dot(normal) > 0.999);
      // In-plane: the 2D predicted covariance; out of plane: σ/√N for the centre's height.
      const Eigen::Matrix3d cov = predicted_covariance(a, sigma);
      const Eigen::Vector3d d = c.center - center;
      const double se_inplane = std::sqrt(std::max(cov(0, 0), cov(1, 1)));
      CHECK(std::abs(d.dot(u)) < 4 * se_inplane + 1e-12);
      CHECK(std::abs(d.dot(v)) < 4 * se_inplane + 1e-12);
      CHECK(std::abs(d.dot(normal)) < 4 * sigma / std::sqrt(60.0));
      CHECK(std::abs(c.radius - radius) < 4 * std::sqrt(cov(2, 2)));
      CHECK(c.rms_m == Approx(sigma * std::sqrt(2.0)).epsilon(0.3));
    }
  }
}

TEST_CASE("circle fits reject bad input with a message naming it", "[circle_fit][errors]") {
  using V2 = Eigen::Vector2d;
  const std::vector<V2> two{{0, 0}, {1, 0}};
  CHECK_THROWS_WITH(omni::fit_circle_kasa(two), Catch::Contains("at least 3 points, got 2"));
  CHECK_THROWS_AS(omni::fit_circle_geometric(two), omni::InvalidArgument);
  const std::vector<V2> collinear{{0, 0}, {1, 1}, {2, 2}, {3, 3}};
  CHECK_THROWS_WITH(omni::fit_circle_kasa(collinear), Catch::Contains("collinear"));
  CHECK_THROWS_WITH(omni::fit_circle_geometric(collinear), Catch::Contains("collinear"));
  const std::vector<V2> coincident{{1, 1}, {1, 1}, {1, 1}};
  CHECK_THROWS_WITH(omni::fit_circle_kasa(coincident), Catch::Contains("coincident"));
  const std::vector<V2> with_nan{{0, 0}, {1, 0}, {0, std::nan("")}};
  CHECK_THROWS_WITH(omni::fit_circle_kasa(with_nan), Catch::Contains("point 2 is not finite"));
  const std::vector<V2> good{{1, 0}, {0, 1}, {-1, 0}};
  const Circle2 bad_start{V2(0, 0), -1.0, 0};
  CHECK_THROWS_WITH(omni::fit_circle_geometric(good, &bad_start),
                    Catch::Contains("invalid initial circle"));
  using V3 = Eigen::Vector3d;
  const std::vector<V3> line3{{0, 0, 0}, {1, 1, 1}, {2, 2, 2}};
  CHECK_THROWS_WITH(omni::fit_circle_3d(line3, CircleMethod::Geometric),
                    Catch::Contains("collinear"));
  CHECK_THROWS_WITH(omni::fit_circle_3d({V3(0, 0, 0), V3(1, 0, 0)}, CircleMethod::Kasa),
                    Catch::Contains("at least 3 points"));
}

TEST_CASE("geometric fit: predicted standard errors match the Monte Carlo spread",
          "[circle_fit][monte_carlo]") {
  // The bounds above rest on σ²·(JᵀJ)⁻¹; check it (JCGM 101 style). With M trials the sample
  // standard deviation has relative standard error 1/√(2M); allow 4 of those.
  const double sigma = 1e-3;
  const int trials = 500;
  const Arc a = make_arc({0.1, 0.2}, 0.25, 0.3, deg(120), 40);
  const Eigen::Matrix3d cov = predicted_covariance(a, sigma);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sum2 = Eigen::Vector3d::Zero();
  for (int t = 0; t < trials; ++t) {
    const Eigen::Vector3d e = error_of(omni::fit_circle_geometric(sample(a, sigma)), a);
    sum += e;
    sum2 += e.cwiseProduct(e);
  }
  const Eigen::Vector3d mean = sum / trials;
  const Eigen::Vector3d sd = (sum2 / trials - mean.cwiseProduct(mean)).cwiseSqrt();
  const double tolerance = 4.0 / std::sqrt(2.0 * trials);
  for (int k = 0; k < 3; ++k) {
    INFO("parameter " << k << ": Monte Carlo sd " << sd[k] << ", predicted "
                      << std::sqrt(cov(k, k)));
    CHECK(sd[k] / std::sqrt(cov(k, k)) == Approx(1.0).margin(tolerance));
  }
}
