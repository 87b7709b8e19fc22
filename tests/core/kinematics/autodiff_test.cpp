// The templated model under Ceres Jets: automatic derivatives of ref_from_cam and of the encoder
// model against the analytic body Jacobian and EncoderModel::derivative.
//
// Ceres includes glog, whose CHECK would replace Catch's: include Ceres first.
#include <ceres/jet.h>

// Catch after Ceres: its CHECK wins.
#include <catch2/catch.hpp>

#include "core/kinematics/two_axis_model.hpp"
#include "tests/core/kinematics/model_fixtures.hpp"

using Jet = ceres::Jet<double, 2>;
using omni::test::uniform;

TEST_CASE("autodiff of ref_from_cam<Jet> equals g·(ω × p + v) from the body Jacobian",
          "[kinematics][autodiff]") {
  for (int trial = 0; trial < 50; ++trial) {
    const omni::TwoAxisModel m =
        trial % 2 ? omni::test::random_model() : omni::test::rig_like_model();
    const auto s = m.to_seed();
    auto jets = [](const Eigen::Vector3d& v) {
      return std::array<Jet, 3>{Jet(v.x()), Jet(v.y()), Jet(v.z())};
    };
    const auto n1 = jets(s.n1), o1 = jets(s.o1), n2 = jets(s.n2), o2 = jets(s.o2);
    const double a = uniform(-3.1, 3.1), b = uniform(-3.1, 3.1);
    const Jet pan(a, 0), tilt(b, 1);
    const Eigen::Vector3d p_in_cam = omni::test::gauss3(1.0);
    const omni::Rigid3<Jet> g = omni::TwoAxisModel::ref_from_cam<Jet>(
        n1.data(), o1.data(), n2.data(), o2.data(), pan, tilt);
    const omni::Vec3<Jet> p_ref = g * p_in_cam.cast<Jet>();

    const omni::Rigid3d gd = m.ref_from_cam(a, b);
    const Eigen::Matrix<double, 6, 2> jb = m.body_jacobian(a, b);
    for (int k = 0; k < 2; ++k) {
      const Eigen::Vector3d expected =
          gd.linear() * (jb.col(k).tail<3>().cross(p_in_cam) + jb.col(k).head<3>());
      for (int i = 0; i < 3; ++i) CHECK(p_ref[i].v[k] == Approx(expected[i]).margin(1e-12));
    }
    for (int i = 0; i < 3; ++i) CHECK(p_ref[i].a == Approx((gd * p_in_cam)[i]).margin(1e-14));
  }
}

TEST_CASE("autodiff of EncoderModel::evaluate<Jet> equals derivative()", "[encoder][autodiff]") {
  omni::EncoderModel e;
  e.scale = 1.0002;
  e.amplitude_rad = {0.003, 0.001};
  e.phase_rad = {0.7, -2.0};
  for (int i = 0; i < 50; ++i) {
    const double r = uniform(-7, 7);
    const Jet amp[2] = {Jet(e.amplitude_rad[0]), Jet(e.amplitude_rad[1])};
    const Jet phase[2] = {Jet(e.phase_rad[0]), Jet(e.phase_rad[1])};
    const Jet t = omni::EncoderModel::evaluate(Jet(r, 0), Jet(e.scale), amp, phase);
    CHECK(t.a == Approx(e.true_from_reading(r)).margin(1e-15));
    CHECK(t.v[0] == Approx(e.derivative(r)).epsilon(1e-14));
  }
}
