// Calibration on rendered images (the simulated reference rig, core/sim): each method recovers the
// true rig within its reported covariance.
#include <unistd.h>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <map>

#include "core/calibration/sequence_calibration.hpp"
#include "core/common/error.hpp"
#include "core/geometry/axis_line_tangent.hpp"
#include "core/sim/experiments.hpp"
#include "core/sim/rig.hpp"
#include "tests/core/calibration/testkit/synthetic_rig.hpp"

namespace {
constexpr double kDeg = M_PI / 180.0;

// The rendered sequences (≈ 0.5 GB each), removed when the test program ends.
struct RenderedDirs {
  std::map<std::string, std::string> dirs;
  ~RenderedDirs() {
    std::error_code ignored;
    for (const auto& entry : dirs) std::filesystem::remove_all(entry.second, ignored);
  }
};

// Rendered once per run of this test program (the cases share the two calibration sequences).
std::string render(const std::string& experiment, double step_deg) {
  static RenderedDirs rendered;
  std::map<std::string, std::string>& done = rendered.dirs;
  const auto it = done.find(experiment);
  if (it != done.end()) return it->second;
  const std::string d = (std::filesystem::temp_directory_path() /
                         ("omni_calib_test_" + experiment + "_" + std::to_string(::getpid())))
                            .string();
  std::filesystem::remove_all(d);
  omni::sim::RunOptions opt;
  opt.plan.experiment = experiment;
  opt.plan.seed = 4;
  opt.plan.step_deg = step_deg;
  opt.out_dir = d;
  omni::sim::run_experiment(omni::sim::load_default_rig(), opt);
  done[experiment] = d;
  return d;
}

Eigen::Matrix<double, 8, 1> axis_errors(const omni::TwoAxisModel& est,
                                        const omni::TwoAxisModel& truth) {
  Eigen::Matrix<double, 8, 1> e;
  e.head<4>() = omni::axis_line_minus(truth.axis1, est.axis1);
  e.tail<4>() = omni::axis_line_minus(truth.axis2, est.axis2);
  return e;
}
}  // namespace

TEST_CASE("inside-out bundle on rendered static targets recovers the axes within 4 sigma") {
  const omni::sim::Rig rig = omni::sim::load_default_rig();
  const std::string dir = render("calib-inside", 1.0);
  omni::SequenceCalibrationReport report;
  const omni::Calibration cal =
      omni::calibrate_from_sequence(dir, omni::AxisMethod::kBundleInside, {}, &report);
  CHECK(report.skipped.empty());
  CHECK(cal.provenance.inputs.at(0) == dir);
  const auto e = axis_errors(cal.model, rig.stage);
  for (int i = 0; i < 8; ++i) {
    INFO(omni::Calibration::parameter_names()[i] << ": error " << e[i] << ", sigma "
                                                 << cal.sigma(i));
    CHECK(std::abs(e[i]) < 4 * cal.sigma(i));
  }
  // and the σ itself is sub-millimetre (several targets; one target gives ≈ 0.15-0.2 mm in the
  // pre-study, docs/simulation.md)
  for (int i : {2, 3, 6, 7}) CHECK(cal.sigma(i) < 5e-4);
}

TEST_CASE("rendered static targets: the encoder repeatability is learnt within its own sigma") {
  // Started three times off the rendered rig's repeatability: the estimate must move to it.
  const omni::sim::Rig rig = omni::sim::load_default_rig();
  const std::string dir = render("calib-inside", 1.0);
  omni::SequenceCalibrationOptions opt;
  opt.bundle.pan_repeatability_rad = 3 * rig.pan_noise.sigma_rad;
  opt.bundle.tilt_repeatability_rad = 3 * rig.tilt_noise.sigma_rad;
  const omni::Calibration cal =
      omni::calibrate_from_sequence(dir, omni::AxisMethod::kBundleInside, opt);
  const omni::NoiseEstimates& n = cal.noise;
  INFO("pan " << n.pan.sigma / kDeg << " +- " << n.pan.sigma_of_sigma / kDeg << " deg (truth "
              << rig.pan_noise.sigma_rad / kDeg << "), tilt " << n.tilt.sigma / kDeg << " +- "
              << n.tilt.sigma_of_sigma / kDeg << " deg (truth " << rig.tilt_noise.sigma_rad / kDeg
              << "); pixel sigma " << n.pixel.at(0).sigma << " +- " << n.pixel.at(0).sigma_of_sigma
              << " px");
  REQUIRE(n.pan.estimated);
  REQUIRE(n.tilt.estimated);
  CHECK(std::abs(n.pan.sigma - rig.pan_noise.sigma_rad) < 3 * n.pan.sigma_of_sigma);
  CHECK(std::abs(n.tilt.sigma - rig.tilt_noise.sigma_rad) < 3 * n.tilt.sigma_of_sigma);
  CHECK(n.pan.sigma_of_sigma < 0.2 * n.pan.sigma);  // a figure that means something
  // The detected dot centres' σ has no rendered truth; it must at least be a sub-pixel figure
  // estimated from the data, not the start value.
  REQUIRE(n.pixel.at(0).estimated);
  CHECK(n.pixel.at(0).sigma < 0.5);
  CHECK(cal.pan_repeatability_rad == n.pan.sigma);
}

TEST_CASE("outside-in on rendered boards: bundle recovers the encoder model the paper ignores") {
  const omni::sim::Rig rig = omni::sim::load_default_rig();
  const std::string dir = render("calib-outside", 10.0);
  omni::SequenceCalibrationOptions opt;
  opt.board = rig.board;
  const omni::Calibration paper = omni::calibrate_from_sequence(dir, omni::AxisMethod::kPaper, opt);
  const omni::Calibration bundle =
      omni::calibrate_from_sequence(dir, omni::AxisMethod::kBundleOutside, opt);
  const double enc_bundle =
      omni::testkit::encoder_curve_error(rig.stage.encoder1, bundle.model.encoder1, -M_PI, M_PI);
  const double enc_paper =
      omni::testkit::encoder_curve_error(rig.stage.encoder1, paper.model.encoder1, -M_PI, M_PI);
  INFO("encoder-1 curve error: bundle " << enc_bundle / kDeg << " deg, paper " << enc_paper / kDeg);
  CHECK(enc_bundle < enc_paper / 3);
  const auto e = axis_errors(bundle.model, rig.stage);
  for (int i = 0; i < 8; ++i) {
    INFO(omni::Calibration::parameter_names()[i] << ": error " << e[i] << ", sigma "
                                                 << bundle.sigma(i));
    CHECK(std::abs(e[i]) < 4 * bundle.sigma(i));
  }
  // Not checked: bundle vs paper on the axes themselves. Both inherit the single link view's
  // weak rotation about the link target (σ ≈ 0.25°, ≈ 9 mm at the axes), which dominates the
  // axis figures of either method on one seed (docs/calibration.md "Outside-in: the link").
}

TEST_CASE("joint bundle of both rendered runs: the inside-out axes and the outside-in encoders") {
  const omni::sim::Rig rig = omni::sim::load_default_rig();
  const std::string inside_dir = render("calib-inside", 1.0);
  const std::string outside_dir = render("calib-outside", 10.0);
  omni::SequenceCalibrationOptions opt;
  opt.board = rig.board;
  const omni::Calibration joint = omni::calibrate_from_sequences(
      {outside_dir, inside_dir}, omni::AxisMethod::kBundleJoint, opt);
  CHECK(joint.provenance.method == "bundle_joint");
  CHECK(joint.provenance.inputs == std::vector<std::string>{outside_dir, inside_dir});
  const omni::Calibration inside =
      omni::calibrate_from_sequence(inside_dir, omni::AxisMethod::kBundleInside, opt);
  // Every parameter estimated, and each within 4σ of the truth (axes and encoders alike).
  Eigen::Matrix<double, 18, 1> e;
  e.head<8>() = axis_errors(joint.model, rig.stage);
  const auto t1 = omni::EncoderLinear::from_model(rig.stage.encoder1);
  const auto t2 = omni::EncoderLinear::from_model(rig.stage.encoder2);
  const auto c1 = omni::EncoderLinear::from_model(joint.model.encoder1);
  const auto c2 = omni::EncoderLinear::from_model(joint.model.encoder2);
  for (int i = 0; i < 5; ++i) {
    e[8 + i] = t1.p[i] - c1.p[i];
    e[13 + i] = t2.p[i] - c2.p[i];
  }
  for (int i = 0; i < 18; ++i) {
    INFO(omni::Calibration::parameter_names()[i] << ": error " << e[i] << ", sigma "
                                                 << joint.sigma(i));
    CHECK(joint.estimated[i]);
    CHECK(std::abs(e[i]) < 4 * joint.sigma(i));
  }
  // The axes as well located as inside-out alone (sub-0.5 mm σ, no link weakness) ...
  for (int i : {2, 3, 6, 7}) CHECK(joint.sigma(i) < 5e-4);
  // ... and the encoders over the full turn far better than inside-out's (±45° of pan).
  const double enc_joint =
      omni::testkit::encoder_curve_error(rig.stage.encoder1, joint.model.encoder1, -M_PI, M_PI);
  const double enc_inside =
      omni::testkit::encoder_curve_error(rig.stage.encoder1, inside.model.encoder1, -M_PI, M_PI);
  INFO("encoder-1 curve error: joint " << enc_joint / kDeg << " deg, inside-out "
                                       << enc_inside / kDeg);
  CHECK(enc_joint < enc_inside / 10);
  CHECK(enc_joint < 0.002 * kDeg);
  // The range covers both runs: a full turn of pan from the sweeps.
  REQUIRE(joint.valid_range.known);
  CHECK(joint.in_calibrated_range(-170 * kDeg, 0.0));
  CHECK(joint.valid_range.pan_min_rad < -40 * kDeg);
  REQUIRE(inside.valid_range.known);
  CHECK_FALSE(inside.in_calibrated_range(170 * kDeg, 0.0));
}
