// The constant-velocity filter that feeds the servo's feed-forward.
#include <catch2/catch.hpp>
#include <random>

#include "core/common/error.hpp"
#include "core/servo/velocity_filter.hpp"

using namespace omni;
using namespace omni::servo;

TEST_CASE("the filter recovers a constant velocity within its reported sigma", "[servo][filter]") {
  VelocityFilterOptions opt;
  opt.measurement_sigma_m = 2e-4;
  opt.accel_noise_m_s2 = 0.05;
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, opt.measurement_sigma_m);
  const Eigen::Vector3d v_true(0.1, -0.02, 0.03);
  const Eigen::Vector3d p0(-0.9, 0.1, 2.0);
  int outside = 0, n = 0;
  for (int trial = 0; trial < 50; ++trial) {
    VelocityFilter f(opt);
    for (int i = 0; i < 90; ++i) {  // 3 s at 30 Hz
      const double t = i / 30.0;
      const Eigen::Vector3d z =
          p0 + v_true * t + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
      REQUIRE(f.update(t, z));
    }
    const Eigen::Vector3d e = f.velocity() - v_true;
    for (int c = 0; c < 3; ++c) {
      ++n;
      if (std::abs(e(c)) > 3.0 * f.velocity_sigma()) ++outside;
    }
    // The prediction 100 ms ahead is within a few measurement sigmas.
    CHECK((f.position_at(90 / 30.0 + 0.1) - (p0 + v_true * (3.0 + 0.1))).norm() < 3e-3);
  }
  CHECK(outside <= n / 50);  // 3σ: ~0.3 % expected; allow 2 %
}

TEST_CASE("the gate rejects an outlier and restarts after repeated rejections", "[servo][filter]") {
  VelocityFilterOptions opt;
  opt.max_consecutive_rejections = 3;
  VelocityFilter f(opt);
  CHECK_THROWS_AS(f.position_at(0.0), InvalidArgument);
  for (int i = 0; i < 30; ++i) f.update(i / 30.0, Eigen::Vector3d(0, 0, 2));
  const Eigen::Vector3d jumped(0.5, 0, 2);
  CHECK_FALSE(f.update(1.0, jumped));
  CHECK_FALSE(f.update(1.0 + 1 / 30.0, jumped));
  CHECK(f.position_at(1.1).x() == Approx(0.0).margin(1e-3));
  CHECK(f.update(1.0 + 2 / 30.0, jumped));  // third in a row: the target really is there
  CHECK(f.position_at(1.1).x() == Approx(0.5));
  CHECK(f.velocity().norm() == 0.0);
  CHECK_THROWS_AS(f.update(0.5, jumped), InvalidArgument);  // time went back
}
