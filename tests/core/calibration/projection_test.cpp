#include <ceres/jet.h>
#include <visp3/core/vpCameraParameters.h>
#include <visp3/core/vpMeterPixelConversion.h>
#include <visp3/core/vpPixelMeterConversion.h>
#include <catch2/catch.hpp>
#include <cstdio>

#include "core/calibration/projection.hpp"
#include "core/calibration/visp_camera.hpp"
#include "core/common/error.hpp"

namespace {
omni::PinholeKud paper_camera() {
  omni::PinholeKud cam;
  cam.px = 7272.7;
  cam.py = 7275.1;
  cam.u0 = 1298.4;
  cam.v0 = 969.2;
  cam.kud = 0.08;
  cam.kdu = -0.079;
  return cam;
}
}  // namespace

TEST_CASE("project_point equals vpMeterPixelConversion::convertPoint with distortion") {
  const omni::PinholeKud cam = paper_camera();
  const vpCameraParameters vp = omni::to_visp(cam);
  REQUIRE(vp.get_projModel() == vpCameraParameters::perspectiveProjWithDistortion);
  for (double X : {-0.3, -0.05, 0.0, 0.12, 0.35}) {
    for (double Y : {-0.25, 0.0, 0.07, 0.2}) {
      const double Z = 1.7;
      double u = 0, v = 0;
      vpMeterPixelConversion::convertPoint(vp, X / Z, Y / Z, u, v);
      const Eigen::Vector2d ours = omni::project_point(cam, Eigen::Vector3d(X, Y, Z));
      CHECK(ours.x() == Approx(u).margin(1e-9));
      CHECK(ours.y() == Approx(v).margin(1e-9));
    }
  }
}

TEST_CASE("project_point with Ceres Jets carries the analytic derivative") {
  using J = ceres::Jet<double, 3>;
  const omni::PinholeKud cam = paper_camera();
  const auto k = cam.parameters();
  const J kj[5] = {J(k[0]), J(k[1]), J(k[2]), J(k[3]), J(k[4])};
  const Eigen::Vector3d p(0.11, -0.07, 1.3);
  omni::Vec3<J> pj(J(p.x(), 0), J(p.y(), 1), J(p.z(), 2));
  const auto uv = omni::project_point<J>(kj, pj);
  const double h = 1e-7;
  for (int i = 0; i < 3; ++i) {
    Eigen::Vector3d dp = p;
    dp[i] += h;
    Eigen::Vector3d dm = p;
    dm[i] -= h;
    const Eigen::Vector2d num =
        (omni::project_point(cam, dp) - omni::project_point(cam, dm)) / (2 * h);
    CHECK(uv.x().v[i] == Approx(num.x()).epsilon(1e-6));
    CHECK(uv.y().v[i] == Approx(num.y()).epsilon(1e-6));
  }
}

TEST_CASE("normalized_from_pixel inverts the projection and kdu matches ViSP's inverse") {
  omni::PinholeKud cam = paper_camera();
  cam.kdu = cam.fitted_kdu(1600.0);
  CHECK(cam.kdu < 0);
  const vpCameraParameters vp = omni::to_visp(cam);
  for (double x : {-0.15, 0.0, 0.1}) {
    for (double y : {-0.12, 0.05}) {
      const Eigen::Vector2d pix = omni::project_point(cam, Eigen::Vector3d(x, y, 1.0));
      const Eigen::Vector2d back = omni::normalized_from_pixel(cam, pix);
      CHECK(back.x() == Approx(x).margin(1e-12));
      CHECK(back.y() == Approx(y).margin(1e-12));
      // ViSP's own pixel->metre map with the fitted kdu: within a small fraction of a pixel.
      double xv = 0, yv = 0;
      vpPixelMeterConversion::convertPoint(vp, pix.x(), pix.y(), xv, yv);
      CHECK(std::abs(xv - x) * cam.px < 0.05);
      CHECK(std::abs(yv - y) * cam.py < 0.05);
    }
  }
}

TEST_CASE("ViSP XML round trip and bad input") {
  const omni::PinholeKud cam = paper_camera();
  const std::string path = "projection_test_camera.xml";
  omni::write_visp_xml(path, "main", cam, 2592, 1944);
  const omni::PinholeKud back = omni::read_visp_xml(path, "main", 2592, 1944);
  CHECK(back.px == Approx(cam.px));
  CHECK(back.kud == Approx(cam.kud));
  CHECK(back.kdu == Approx(cam.kdu));
  CHECK_THROWS_AS(omni::read_visp_xml(path, "nosuchcamera"), omni::FormatError);
  CHECK_THROWS_AS(omni::read_visp_xml("no_such_file.xml", "main"), omni::FormatError);
  std::remove(path.c_str());
  omni::PinholeKud bad = cam;
  bad.px = -1;
  CHECK_THROWS_AS(bad.validate(), omni::InvalidArgument);
}
