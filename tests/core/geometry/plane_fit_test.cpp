// PCA plane fit on noisy synthetic patches; bounds from the noise: with isotropic noise σ the
// normal tilts by σ/√(Σ s_i²) (s_i the in-plane coordinate along the tilt direction) and the plane
// shifts by σ/√N along its normal; a fit passes within 4 standard errors.
#include <catch2/catch.hpp>

#include <Eigen/Geometry>

#include "core/common/error.hpp"
#include "core/geometry/plane_fit.hpp"
#include "tests/core/geometry/test_random.hpp"

using omni::test::gauss3;
using omni::test::uniform;

TEST_CASE("PCA plane recovers a known plane within the noise bound", "[plane_fit]") {
  const double sigma = 2e-4;
  for (int trial = 0; trial < 30; ++trial) {
    const Eigen::Vector3d normal = omni::test::random_unit();
    const Eigen::Vector3d origin = gauss3(1.0);
    const Eigen::Vector3d u = normal.unitOrthogonal(), v = normal.cross(u);
    std::vector<Eigen::Vector3d> pts;
    std::vector<Eigen::Vector2d> st;
    for (int i = 0; i < 100; ++i) {
      const Eigen::Vector2d s(uniform(-0.2, 0.2), uniform(-0.1, 0.1));
      st.push_back(s);
    }
    // Order the points counter-clockwise about `normal` so that the sign is defined.
    std::sort(st.begin(), st.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
      return std::atan2(a.y(), a.x()) < std::atan2(b.y(), b.x());
    });
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (const auto& s : st) {
      pts.push_back(origin + s.x() * u + s.y() * v + gauss3(sigma));
      mean += s / 100.0;
    }
    double su = 0, sv = 0;
    for (const auto& s : st) {
      su += std::pow(s.x() - mean.x(), 2);
      sv += std::pow(s.y() - mean.y(), 2);
    }
    const omni::Plane plane = omni::fit_plane_pca(pts);
    CHECK(plane.normal.norm() == Approx(1.0));
    REQUIRE(plane.normal.dot(normal) > 0);
    CHECK(std::abs(plane.normal.dot(u)) < 4 * sigma / std::sqrt(su));
    CHECK(std::abs(plane.normal.dot(v)) < 4 * sigma / std::sqrt(sv));
    CHECK(std::abs(normal.dot(plane.centroid - origin)) < 4 * sigma / std::sqrt(100.0));
    CHECK(plane.rms_m == Approx(sigma).epsilon(0.3));
    CHECK(std::abs(plane.signed_distance(plane.project(pts[0]))) < 1e-15);
  }
}

TEST_CASE("PCA plane rejects too few, collinear and non-finite points", "[plane_fit][errors]") {
  using V3 = Eigen::Vector3d;
  CHECK_THROWS_WITH(omni::fit_plane_pca({V3(0, 0, 0), V3(1, 0, 0)}),
                    Catch::Contains("at least 3 points, got 2"));
  CHECK_THROWS_WITH(omni::fit_plane_pca({V3(0, 0, 0), V3(1, 2, 3), V3(2, 4, 6), V3(-1, -2, -3)}),
                    Catch::Contains("collinear"));
  CHECK_THROWS_WITH(omni::fit_plane_pca({V3(0, 0, 0), V3(1, 0, 0), V3(0, INFINITY, 0)}),
                    Catch::Contains("point 2 is not finite"));
  CHECK_THROWS_AS(omni::fit_plane_pca({}), omni::InvalidArgument);
}
