// The calibrated range (Calibration::valid_range) and measure_point's "extrapolated" message.
#include <catch2/catch.hpp>
#include <cmath>

#include "core/calibration/calibration.hpp"
#include "core/measure/point_measurement.hpp"
#include "tests/core/calibration/testkit/synthetic_rig.hpp"

namespace {
constexpr double kDeg = M_PI / 180.0;

omni::Calibration calibration_over(double pan_lo_deg, double pan_hi_deg, double tilt_lo_deg,
                                   double tilt_hi_deg) {
  omni::Calibration cal;
  cal.model = omni::testkit::make_rig(true).truth;
  cal.pan_repeatability_rad = 1.7e-5;
  cal.tilt_repeatability_rad = 1.7e-5;
  cal.valid_range.add(pan_lo_deg * kDeg, tilt_lo_deg * kDeg);
  cal.valid_range.add(pan_hi_deg * kDeg, tilt_hi_deg * kDeg);
  return cal;
}

omni::MeasuredPoint measure(const omni::Calibration& cal, double pan_deg, double tilt_deg) {
  const omni::Rigid3d cam_from_target(Eigen::Translation3d(0.01, -0.02, 1.5));
  const omni::Matrix6d pose_cov = omni::Matrix6d::Identity() * 1e-10;
  return omni::measure_point(cal, pan_deg * kDeg, tilt_deg * kDeg, cam_from_target, pose_cov,
                             Eigen::Vector3d::Zero());
}
}  // namespace

TEST_CASE("measure_point flags readings outside the calibrated range, and only those") {
  // the shipped inside-out calibration's range: its static targets' pans
  const omni::Calibration cal = calibration_over(-46.0, 50.0, -20.0, 21.0);
  SECTION("inside, and within the 2 degree margin: no message") {
    for (const auto& [pan, tilt] :
         {std::pair<double, double>{0, 0}, {-46, -20}, {30, 10}, {51.5, 22.5}, {-47.9, -21.9}}) {
      INFO("pan " << pan << ", tilt " << tilt);
      const omni::MeasuredPoint p = measure(cal, pan, tilt);
      CHECK(p.ok());
      CHECK(p.message.empty());
      CHECK(cal.in_calibrated_range(pan * kDeg, tilt * kDeg));
    }
  }
  SECTION("pan outside: still a measurement, with the reason") {
    const omni::MeasuredPoint p = measure(cal, 330.0, 0.0);
    CHECK(p.ok());
    CHECK(p.message == "extrapolated: pan 330.00° outside the calibrated range [-46.00°, 50.00°]");
    CHECK_FALSE(cal.in_calibrated_range(330 * kDeg, 0.0));
    // the point itself is what it would be without the range
    omni::Calibration unknown = cal;
    unknown.valid_range = {};
    const omni::MeasuredPoint q = measure(unknown, 330.0, 0.0);
    CHECK(q.message.empty());
    CHECK((q.p_in_ref - p.p_in_ref).norm() == 0.0);
  }
  SECTION("just past the margin, and both axes outside") {
    CHECK(measure(cal, -48.1, 0).message.find("pan -48.10°") != std::string::npos);
    const std::string m = measure(cal, 60.0, -45.0).message;
    CHECK(m.rfind("extrapolated: pan 60.00°", 0) == 0);
    CHECK(m.find("; tilt -45.00° outside the calibrated range [-20.00°, 21.00°]") !=
          std::string::npos);
  }
}

TEST_CASE("an axis calibrated over a full turn covers every reading") {
  // the outside-in sweeps: pan 0..358° in 2° steps, tilt 0..358°
  const omni::Calibration cal = calibration_over(0.0, 358.0, 0.0, 358.0);
  for (double pan : {-3.0, -170.0, 200.0, 357.0}) {
    INFO("pan " << pan);
    CHECK(measure(cal, pan, -3.0).message.empty());
  }
  // a 300° span is not a full turn
  const omni::Calibration part = calibration_over(0.0, 300.0, -10.0, 10.0);
  CHECK_FALSE(measure(part, -10.0, 0.0).message.empty());
  CHECK(measure(part, 150.0, 0.0).message.empty());
}
