// AxisLine invariants and its Ceres manifold. The manifold checks are Ceres' own invariants
// (ceres/manifold_test_utils.h states them; that header needs gmock, so they are written out here):
// Plus(x, 0) == x, Minus(x, x) == 0, Minus(Plus(x, δ), x) == δ, Plus(x, Minus(y, x)) == y, the
// Jacobians match numeric differentiation, and MinusJacobian · PlusJacobian == I.
// Ceres (and with it glog, whose CHECK would replace Catch's) must come before Catch.
#include "core/geometry/axis_line_manifold.hpp"

// Catch after Ceres: its CHECK wins.
#include <catch2/catch.hpp>

#include "core/common/error.hpp"
#include "core/geometry/axis_line.hpp"
#include "tests/core/geometry/test_random.hpp"

using omni::AxisLine;
using omni::AxisLineManifold;
using omni::test::gauss3;
using omni::test::random_unit;

namespace {

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Vec4 = Eigen::Vector4d;

AxisLine random_line() { return AxisLine::make(random_unit(), gauss3(0.5)); }

Vec6 packed(const AxisLine& l) {
  Vec6 v;
  omni::pack_axis_line(l, v.data());
  return v;
}

Vec4 random_delta(double scale) {
  return Vec4(omni::test::gauss(scale), omni::test::gauss(scale), omni::test::gauss(scale),
              omni::test::gauss(scale));
}

}  // namespace

TEST_CASE("AxisLine::make normalises and canonicalises", "[axis_line]") {
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Vector3d n = random_unit() * omni::test::uniform(0.1, 10);
    const Eigen::Vector3d p = gauss3(1.0);
    const AxisLine l = AxisLine::make(n, p);
    CHECK(l.direction.norm() == Approx(1.0).epsilon(1e-15));
    CHECK(std::abs(l.point.dot(l.direction)) < 1e-15);
    CHECK(l.distance_to(p) < 1e-15);
    CHECK((l.direction - n.normalized()).norm() < 1e-15);
  }
}

TEST_CASE("AxisLine::make rejects zero and non-finite input by name", "[axis_line][errors]") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_WITH(AxisLine::make(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()),
                    Catch::Contains("zero direction"));
  CHECK_THROWS_AS(AxisLine::make(Eigen::Vector3d(nan, 0, 1), Eigen::Vector3d::Zero()),
                  omni::InvalidArgument);
  CHECK_THROWS_WITH(AxisLine::make(Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0, nan, 0)),
                    Catch::Contains("non-finite"));
  CHECK_THROWS_AS(AxisLine().plus(Vec4(nan, 0, 0, 0)), omni::InvalidArgument);
}

TEST_CASE("AxisLine::transformed carries the line with the frame", "[axis_line]") {
  for (int trial = 0; trial < 20; ++trial) {
    const AxisLine l = random_line();
    const omni::Rigid3d b_from_a = omni::make_rigid<double>(
        omni::rotation_about<double>(random_unit(), omni::test::uniform(-3, 3)), gauss3(1.0));
    const AxisLine lb = l.transformed(b_from_a);
    for (double t : {-1.0, 0.5, 2.0}) {
      CHECK(lb.distance_to(b_from_a * (l.point + t * l.direction)) < 1e-14);
    }
    CHECK((lb.direction - b_from_a.linear() * l.direction).norm() < 1e-15);
  }
}

TEST_CASE("AxisLine::plus is smooth across the tangent-basis switch", "[axis_line][manifold]") {
  // The basis switches helper axis where |n_x| = 0.9; a path of updates crossing it must be
  // continuous in the point (the old recomputed-basis update jumped there).
  const AxisLine l = AxisLine::make(Eigen::Vector3d(0.89, std::sqrt(1 - 0.89 * 0.89), 0),
                                    Eigen::Vector3d(0, 0, 0.3));
  Eigen::Vector3d prev = l.plus(Vec4(0, 0, 0.01, 0.02)).point;
  double worst_jump = 0;
  for (int i = 1; i <= 200; ++i) {
    const double a = 0.001 * i;  // rotates the direction through |n_x| = 0.9
    const AxisLine m = l.plus(Vec4(a, a, 0.01, 0.02));
    worst_jump = std::max(worst_jump, (m.point - prev).norm());
    prev = m.point;
  }
  CHECK(worst_jump < 1e-3);
}

TEST_CASE("AxisLineManifold satisfies Ceres' manifold invariants", "[axis_line][manifold]") {
  const AxisLineManifold manifold;
  REQUIRE(manifold.AmbientSize() == 6);
  REQUIRE(manifold.TangentSize() == 4);
  for (int trial = 0; trial < 100; ++trial) {
    AxisLine line = random_line();
    if (trial % 10 == 0) line = AxisLine::make(Eigen::Vector3d(0.95, 0.3, 0.1), gauss3(0.5));
    const Vec6 x = packed(line);

    // Plus(x, 0) == x and Minus(x, x) == 0.
    Vec6 x0;
    REQUIRE(manifold.Plus(x.data(), Vec4::Zero().eval().data(), x0.data()));
    CHECK((x0 - x).norm() < 1e-15);
    Vec4 zero;
    REQUIRE(manifold.Minus(x.data(), x.data(), zero.data()));
    CHECK(zero.norm() < 1e-15);

    // Minus(Plus(x, δ), x) == δ for |δ_direction| < π.
    const Vec4 delta = random_delta(0.3);
    Vec6 y;
    REQUIRE(manifold.Plus(x.data(), delta.data(), y.data()));
    Vec4 back;
    REQUIRE(manifold.Minus(y.data(), x.data(), back.data()));
    CHECK((back - delta).norm() < 1e-12);

    // Plus(x, Minus(y, x)) == y for any other line y.
    const Vec6 y2 = packed(random_line());
    Vec4 d2;
    REQUIRE(manifold.Minus(y2.data(), x.data(), d2.data()));
    Vec6 y2_again;
    REQUIRE(manifold.Plus(x.data(), d2.data(), y2_again.data()));
    CHECK((y2_again - y2).norm() < 1e-12);

    // Jacobians against central differences.
    Eigen::Matrix<double, 6, 4, Eigen::RowMajor> jp;
    REQUIRE(manifold.PlusJacobian(x.data(), jp.data()));
    Eigen::Matrix<double, 6, 4> jp_num;
    const double h = 1e-6;
    for (int k = 0; k < 4; ++k) {
      Vec4 dp = Vec4::Zero(), dm = Vec4::Zero();
      dp[k] = h;
      dm[k] = -h;
      Vec6 xp, xm;
      manifold.Plus(x.data(), dp.data(), xp.data());
      manifold.Plus(x.data(), dm.data(), xm.data());
      jp_num.col(k) = (xp - xm) / (2 * h);
    }
    CHECK((jp - jp_num).cwiseAbs().maxCoeff() < 1e-8);

    Eigen::Matrix<double, 4, 6, Eigen::RowMajor> jm;
    REQUIRE(manifold.MinusJacobian(x.data(), jm.data()));
    // Numeric d Minus(y, x)/dy along the manifold's own tangent directions: J_minus · J_plus == I.
    CHECK((jm * jp - Eigen::Matrix4d::Identity()).cwiseAbs().maxCoeff() < 1e-14);
    // And against finite differences of Minus along the ambient directions that stay valid lines.
    Eigen::Matrix<double, 4, 6> jm_num;
    for (int k = 0; k < 6; ++k) {
      Vec6 yp = x, ym = x;
      yp[k] += h;
      ym[k] -= h;
      Vec4 mp, mm;
      manifold.Minus(yp.data(), x.data(), mp.data());
      manifold.Minus(ym.data(), x.data(), mm.data());
      jm_num.col(k) = (mp - mm) / (2 * h);
    }
    // Minus canonicalises y: compare on the tangent image, where both must agree exactly.
    CHECK(((jm - jm_num) * jp).cwiseAbs().maxCoeff() < 1e-8);
  }
}

TEST_CASE("AxisLineManifold reports invalid blocks instead of throwing", "[axis_line][errors]") {
  const AxisLineManifold manifold;
  const double zero_line[6] = {0, 0, 0, 1, 2, 3};
  const double delta[4] = {0.1, 0, 0, 0};
  double out[6];
  CHECK_FALSE(manifold.Plus(zero_line, delta, out));
  double jac[24];
  CHECK_FALSE(manifold.PlusJacobian(zero_line, jac));
  CHECK_FALSE(manifold.MinusJacobian(zero_line, jac));
  CHECK_THROWS_AS(omni::unpack_axis_line(zero_line), omni::InvalidArgument);
}
