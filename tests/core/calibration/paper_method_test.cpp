#include <catch2/catch.hpp>
#include <cmath>

#include "core/calibration/paper_method.hpp"
#include "core/common/error.hpp"
#include "tests/core/calibration/testkit/synthetic_rig.hpp"

namespace {
constexpr double kDeg = M_PI / 180.0;
double dir_err_deg(const omni::AxisLine& a, const omni::AxisLine& b) {
  return std::acos(std::min(1.0, a.direction.dot(b.direction))) / kDeg;
}
}  // namespace

TEST_CASE("paper method is exact on noise-free full circles (Kåsa unbiased, all corners)") {
  omni::testkit::SyntheticRig rig = omni::testkit::make_rig(false);
  rig.pixel_sigma_px = 0;
  rig.repeatability_rad = 0;
  std::mt19937 rng(1);
  omni::testkit::SweepOptions sweep;
  sweep.pan_step_deg = 5;
  sweep.tilt_step_deg = 5;
  const omni::OutsideInData data = omni::testkit::simulate_outside_in(rig, rng, sweep);
  omni::PaperDiagnostics diag;
  const omni::Calibration cal = omni::calibrate_paper(data, {}, &diag);
  CHECK(dir_err_deg(cal.model.axis1, rig.truth.axis1) < 1e-6);
  CHECK(dir_err_deg(cal.model.axis2, rig.truth.axis2) < 1e-6);
  CHECK(cal.model.axis1.distance_to(rig.truth.axis1.point) < 1e-8);
  CHECK(cal.model.axis2.distance_to(rig.truth.axis2.point) < 1e-8);
  // every corner gave a trajectory, and chaining found all four cameras
  CHECK(diag.trajectories_in_aux0[0].size() == rig.board_points.size());
  for (size_t c = 1; c < rig.aux_cameras.size(); ++c) {
    const omni::Rigid3d truth = rig.aux_from_ref[0] * rig.aux_from_ref[c].inverse();
    CHECK((diag.aux0_from_aux[c].translation() - truth.translation()).norm() < 1e-8);
  }
  CHECK(cal.provenance.method == "paper");
  CHECK_FALSE(cal.estimated[0]);
}

TEST_CASE("paper method on noisy data: the seed's accuracy, and refuses bad data with a reason") {
  const omni::testkit::SyntheticRig rig = omni::testkit::make_rig(false);
  std::mt19937 rng(7);
  const omni::OutsideInData data = omni::testkit::simulate_outside_in(rig, rng);
  const omni::Calibration cal = omni::calibrate_paper(data);
  INFO("axis1 dir " << dir_err_deg(cal.model.axis1, rig.truth.axis1) << " deg, pos "
                    << cal.model.axis1.distance_to(rig.truth.axis1.point) * 1e3 << " mm");
  INFO("axis2 dir " << dir_err_deg(cal.model.axis2, rig.truth.axis2) << " deg, pos "
                    << cal.model.axis2.distance_to(rig.truth.axis2.point) * 1e3 << " mm");
  // The seed's own scale of error (its Table 1: 0.21-0.54 mm): the link and chaining poses
  // dominate, not the circle fits.
  CHECK(dir_err_deg(cal.model.axis1, rig.truth.axis1) < 0.1);
  CHECK(dir_err_deg(cal.model.axis2, rig.truth.axis2) < 0.1);
  CHECK(cal.model.axis1.distance_to(rig.truth.axis1.point) < 1e-3);
  CHECK(cal.model.axis2.distance_to(rig.truth.axis2.point) < 1e-3);
  CHECK(cal.residuals.rms_px == Approx(rig.pixel_sigma_px).epsilon(0.3));

  SECTION("a sweep of 1 degree is refused") {
    omni::testkit::SweepOptions sweep;
    sweep.pan_step_deg = 0.1;
    sweep.pan_range_deg = 1.0;
    std::mt19937 r2(3);
    const auto small = omni::testkit::simulate_outside_in(rig, r2, sweep);
    try {
      omni::calibrate_paper(small);
      FAIL("expected CalibrationError");
    } catch (const omni::CalibrationError& e) {
      INFO(e.what());
      CHECK(std::string(e.what()).find("axis 1 turns only") != std::string::npos);
    }
  }
  SECTION("a view with a missing corner is malformed input") {
    omni::OutsideInData bad = data;
    bad.views[3].corners_px.pop_back();
    CHECK_THROWS_AS(omni::calibrate_paper(bad), omni::InvalidArgument);
  }
}
