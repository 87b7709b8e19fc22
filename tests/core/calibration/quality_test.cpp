// The bundle's noise estimation, determinism and quality gates at point level (the synthetic rig
// of the testkit: exact projections, Gaussian pixel and reading noise of known σ).
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>

#include "core/calibration/bundle.hpp"
#include "core/calibration/calibration_file.hpp"
#include "core/common/error.hpp"
#include "tests/core/calibration/testkit/synthetic_rig.hpp"

namespace {
constexpr double kDeg = M_PI / 180.0;

// Seven static targets 2 m out over pan −45…+45° and a ±6° × ±4° grid around each (the
// reference rig's inside-out plan), one reading per view.
omni::InsideOutData inside_out(const omni::testkit::SyntheticRig& rig, std::mt19937& rng) {
  const std::vector<std::pair<double, double>> at = {{-45, 3}, {-30, -4}, {-15, 6}, {0, 0},
                                                     {15, -6}, {30, 4},   {45, -2}};
  const auto targets = omni::testkit::place_targets(rig, at, 2.0);
  omni::InsideOutData all;
  for (size_t j = 0; j < at.size(); ++j) {
    std::vector<std::pair<double, double>> readings;
    for (double dt : {-4.0, 0.0, 4.0})
      for (double dp : {-6.0, -3.0, 0.0, 3.0, 6.0})
        readings.emplace_back(at[j].first + dp, at[j].second + dt);
    const omni::InsideOutData d =
        omni::testkit::simulate_inside_out(rig, {targets[j]}, readings, rng);
    if (all.targets.empty()) all.camera = d.camera;
    all.targets.push_back(d.targets.front());
    for (omni::TargetView v : d.views) {
      v.target = static_cast<int>(j);
      v.frame = "target " + std::to_string(j + 1) + " " + v.frame;  // a frame of its own
      all.views.push_back(v);
    }
  }
  return all;
}

omni::testkit::SyntheticRig noisy_rig() {
  omni::testkit::SyntheticRig rig = omni::testkit::make_rig(false);
  rig.pixel_sigma_px = 0.03;
  rig.repeatability_rad = 0.003 * kDeg;  // three times the start value of BundleOptions
  return rig;
}

omni::BundleOptions fixed_harmonics() {
  omni::BundleOptions opt;
  opt.harmonics = omni::BundleOptions::Harmonics::Fixed;  // the rig's encoders have none
  return opt;
}
}  // namespace

TEST_CASE("variance components: pixel sigma and repeatability recovered within their own sigma") {
  const omni::testkit::SyntheticRig rig = noisy_rig();
  std::mt19937 rng(7);
  const omni::InsideOutData data = inside_out(rig, rng);
  REQUIRE(data.views.size() == 105);
  const omni::Calibration cal = omni::calibrate_bundle_inside_out(data, fixed_harmonics());
  const omni::NoiseEstimates& n = cal.noise;
  REQUIRE(n.pixel.size() == 1);
  const omni::VarianceEstimate& px = n.pixel[0];
  INFO("pixel sigma " << px.sigma << " +- " << px.sigma_of_sigma << " px (truth "
                      << rig.pixel_sigma_px << "), redundancy " << px.redundancy << " of "
                      << px.observations << ", " << n.rounds << " rounds");
  INFO("pan repeatability " << n.pan.sigma / kDeg << " +- " << n.pan.sigma_of_sigma / kDeg
                            << " deg, tilt " << n.tilt.sigma / kDeg << " +- "
                            << n.tilt.sigma_of_sigma / kDeg << " deg (truth "
                            << rig.repeatability_rad / kDeg << "), redundancy " << n.pan.redundancy
                            << " / " << n.tilt.redundancy << " of " << n.pan.observations);
  REQUIRE(px.estimated);
  REQUIRE(n.pan.estimated);
  REQUIRE(n.tilt.estimated);
  // Within 3 of their own σ (the σ of a variance component: σ/√(2r)).
  CHECK(std::abs(px.sigma - rig.pixel_sigma_px) < 3 * px.sigma_of_sigma);
  CHECK(std::abs(n.pan.sigma - rig.repeatability_rad) < 3 * n.pan.sigma_of_sigma);
  CHECK(std::abs(n.tilt.sigma - rig.repeatability_rad) < 3 * n.tilt.sigma_of_sigma);
  // ... and those σ are small enough to mean something: ≈ 1 % and ≈ 7 %.
  CHECK(px.sigma_of_sigma < 0.02 * px.sigma);
  CHECK(n.pan.sigma_of_sigma < 0.1 * n.pan.sigma);
  // The redundancy is the count minus what the parameters absorb (not the count).
  CHECK(px.redundancy < px.observations - 200);
  CHECK(px.redundancy > 0.9 * px.observations);
  // Used for the measurement's Σ_ang, and the start value (0.001°) left behind.
  CHECK(cal.pan_repeatability_rad == n.pan.sigma);
  CHECK(cal.tilt_repeatability_rad == n.tilt.sigma);
  INFO("sigma inflation " << cal.quality.sigma_inflation << ": " << cal.quality.weakest_direction);
  CHECK(cal.quality.status == omni::CalibrationQuality::Status::kPassed);
}

TEST_CASE("the views of one frame share its reading's error: one angle correction per frame") {
  const omni::testkit::SyntheticRig rig = noisy_rig();
  std::mt19937 rng(11);
  // Pairs of targets 5° apart, so that most frames show two: both views carry the one draw of
  // that frame's reading error, which counted twice would make the calibration overconfident.
  const auto targets = omni::testkit::place_targets(
      rig, {{-40, 2}, {-35, 2}, {0, -3}, {5, -3}, {35, 1}, {40, 1}}, 2.0);
  std::vector<std::pair<double, double>> readings;
  for (double centre : {-37.5, 2.5, 37.5})
    for (double dt : {-4.0, 0.0, 4.0})
      for (double dp : {-6.0, -3.0, 0.0, 3.0, 6.0}) readings.emplace_back(centre + dp, dt);
  const omni::InsideOutData data = omni::testkit::simulate_inside_out(rig, targets, readings, rng);
  std::set<std::string> frames;
  for (const omni::TargetView& v : data.views) frames.insert(v.frame);
  const double n_frames = static_cast<double>(frames.size());
  INFO(data.views.size() << " views in " << n_frames << " frames");
  REQUIRE(data.views.size() > 1.5 * n_frames);
  omni::BundleOptions opt = fixed_harmonics();
  opt.keep_failed = true;
  const omni::Calibration cal = omni::calibrate_bundle_inside_out(data, opt);
  const omni::NoiseEstimates& n = cal.noise;
  INFO("pan repeatability " << n.pan.sigma / kDeg << " +- " << n.pan.sigma_of_sigma / kDeg
                            << " deg (truth " << rig.repeatability_rad / kDeg << "), redundancy "
                            << n.pan.redundancy << " / " << n.tilt.redundancy);
  REQUIRE(n.pan.estimated);
  // One draw per frame: the redundancy is the frames less what the encoder model absorbs (with
  // a correction per view it would be near the number of views).
  CHECK(n.pan.redundancy < n_frames);
  CHECK(n.pan.redundancy > n_frames - 12);
  CHECK(n.tilt.redundancy < n_frames);
  CHECK(std::abs(n.pan.sigma - rig.repeatability_rad) < 3 * n.pan.sigma_of_sigma);
  CHECK(std::abs(n.tilt.sigma - rig.repeatability_rad) < 3 * n.tilt.sigma_of_sigma);

  // Views named as one frame must agree in their readings, or the data are refused naming it.
  omni::InsideOutData bad = data;
  size_t second = 0;
  for (size_t i = 1; i < bad.views.size() && !second; ++i)
    if (bad.views[i].frame == bad.views[i - 1].frame) second = i;
  REQUIRE(second > 0);
  bad.views[second].pan_reading_rad += 0.001 * kDeg;
  try {
    omni::calibrate_bundle_inside_out(bad, opt);
    FAIL("views of one frame with different readings were accepted");
  } catch (const omni::InvalidArgument& e) {
    const std::string what = e.what();
    INFO(what);
    CHECK(what.find("frame " + bad.views[second].frame) != std::string::npos);
    CHECK(what.find("readings differ") != std::string::npos);
  }
}

TEST_CASE("a given pixel sigma and repeatability are used as given, and say so") {
  const omni::testkit::SyntheticRig rig = noisy_rig();
  std::mt19937 rng(8);
  const omni::InsideOutData data = inside_out(rig, rng);
  omni::BundleOptions opt = fixed_harmonics();
  opt.pixel_sigma_px = 0.05;
  opt.pan_repeatability_rad = opt.tilt_repeatability_rad = 0.002 * kDeg;
  opt.estimate_repeatability = false;
  const omni::Calibration cal = omni::calibrate_bundle_inside_out(data, opt);
  CHECK_FALSE(cal.noise.pixel.at(0).estimated);
  CHECK(cal.noise.pixel.at(0).sigma == 0.05);
  CHECK(cal.noise.pixel.at(0).note == "given");
  CHECK_FALSE(cal.noise.pan.estimated);
  CHECK(cal.noise.pan.note == "given");
  CHECK(cal.pan_repeatability_rad == 0.002 * kDeg);
}

TEST_CASE("the calibration is bit-identical on 1 and 2 threads") {
  const omni::testkit::SyntheticRig rig = noisy_rig();
  std::mt19937 rng(9);
  const omni::InsideOutData data = inside_out(rig, rng);
  omni::BundleOptions one = fixed_harmonics(), two = fixed_harmonics();
  one.num_threads = 1;
  two.num_threads = 2;
  omni::Calibration a = omni::calibrate_bundle_inside_out(data, one);
  omni::Calibration b = omni::calibrate_bundle_inside_out(data, two);
  a.provenance.date_utc = b.provenance.date_utc = "";
  // The JSON is written with 17 significant digits: equal text is equal bits.
  CHECK(omni::calibration_to_json(a) == omni::calibration_to_json(b));
  CHECK(a.covariance == b.covariance);
  CHECK(a.model.axis1.point == b.model.axis1.point);
}

TEST_CASE("the joint calibration is bit-identical whatever the heap held before") {
  // Ceres orders the blocks of an elimination group by address, and the joint bundle's blocks
  // come from several arrays on the heap: were the ordering left to Ceres, where the heap put
  // them (what the process ran before) would decide the order of the sums, and the last bits.
  const omni::testkit::SyntheticRig rig = noisy_rig();
  std::mt19937 rng(13);
  omni::testkit::SweepOptions sweep;
  sweep.pan_step_deg = sweep.tilt_step_deg = 6.0;
  const omni::OutsideInData outside = omni::testkit::simulate_outside_in(rig, rng, sweep);
  const omni::InsideOutData inside = inside_out(rig, rng);
  const omni::BundleOptions opt = fixed_harmonics();
  omni::Calibration a = omni::calibrate_bundle_joint(outside, inside, opt);
  a.provenance.date_utc = "";
  for (unsigned history = 0; history < 6; ++history) {
    // Another history: blocks of random sizes, every other one freed, leave holes in which the
    // bundle's arrays land in another order.
    std::mt19937 sizes(history);
    std::vector<std::vector<char>> held(400);
    for (auto& h : held) h.resize(16 + sizes() % 8192);
    for (size_t i = 0; i < held.size(); i += 2) std::vector<char>().swap(held[i]);
    omni::Calibration b = omni::calibrate_bundle_joint(outside, inside, opt);
    b.provenance.date_utc = "";
    INFO("history " << history);
    CHECK(omni::calibration_to_json(a) == omni::calibration_to_json(b));
    CHECK(a.covariance == b.covariance);
  }
}

// One frame in ten shows a neighbouring target while its tag names the aimed one: the reported
// case (two identical targets in one view; 246 px RMS, 5104 of 5108 points outliers, written with
// exit 0).
omni::InsideOutData confused_targets() {
  const omni::testkit::SyntheticRig rig = noisy_rig();
  std::mt19937 rng(10);
  omni::InsideOutData data = inside_out(rig, rng);
  const int n_targets = static_cast<int>(data.targets.size());
  for (size_t i = 0; i < data.views.size(); i += 10) {
    data.views[i].target = (data.views[i].target + 1) % n_targets;
  }
  return data;
}

// The same, returned marked failed (as `calibrate --force` writes it); computed once.
const omni::Calibration& confused_calibration() {
  static const omni::Calibration cal = [] {
    omni::BundleOptions keep = fixed_harmonics();
    keep.keep_failed = true;
    return omni::calibrate_bundle_inside_out(confused_targets(), keep);
  }();
  return cal;
}

TEST_CASE("views of the wrong target (identical targets confused) are refused with the reason") {
  try {
    omni::calibrate_bundle_inside_out(confused_targets(), fixed_harmonics());
    FAIL("a calibration from confused targets was accepted");
  } catch (const omni::CalibrationError& e) {
    const std::string what = e.what();
    INFO(what);
    CHECK(what.find("refused") != std::string::npos);
    CHECK(what.find("inside-out data") != std::string::npos);
    CHECK(what.find("several identical targets in one view") != std::string::npos);
  }
  const omni::Calibration& cal = confused_calibration();
  REQUIRE(cal.quality.failed());
  REQUIRE(cal.quality.data_sets.size() == 1);
  const omni::DataSetFit& f = cal.quality.data_sets.front();
  INFO("robust sigma " << f.robust_sigma_px << " px, per-view " << f.view_sigma_px
                       << " px, outliers " << f.outliers << " of " << f.points);
  // Exactly the confused views are named, and only they.
  CHECK(f.inconsistent_views == 11);
  REQUIRE_FALSE(f.inconsistent_view_names.empty());
  // (named by their frames: views 1 and 11 are the first target's readings 1 and 11)
  CHECK(f.inconsistent_view_names.front() == "frame target 1 reading 1");
  if (f.inconsistent_view_names.size() > 1)
    CHECK(f.inconsistent_view_names[1] == "frame target 1 reading 11");
  // The per-view fit is the detection noise: the wrong views are still views of a target.
  CHECK(f.view_sigma_px == Approx(0.03).epsilon(0.1));
}

TEST_CASE("a calibration marked failed is refused by the loader unless inspected") {
  const omni::Calibration& cal = confused_calibration();
  REQUIRE(cal.quality.failed());
  const std::string path =
      (std::filesystem::temp_directory_path() / "omni_failed_calibration.json").string();
  omni::write_calibration(path, cal);
  try {
    omni::read_calibration(path);
    FAIL("a failed calibration was loaded for measuring");
  } catch (const omni::CalibrationError& e) {
    const std::string what = e.what();
    CHECK(what.find(path) != std::string::npos);
    CHECK(what.find("failed its quality checks") != std::string::npos);
    CHECK(what.find(cal.quality.reasons.front().substr(0, 40)) != std::string::npos);
  }
  const omni::Calibration back = omni::read_calibration(path, omni::FailedCalibration::kAllow);
  CHECK(back.quality.failed());
  CHECK(back.quality.reasons == cal.quality.reasons);
  CHECK(back.quality.limits.max_outlier_fraction == cal.quality.limits.max_outlier_fraction);
  CHECK(back.noise.pixel.at(0).sigma == cal.noise.pixel.at(0).sigma);
  CHECK(back.noise.pan.redundancy == cal.noise.pan.redundancy);
  std::filesystem::remove(path);
}

TEST_CASE("a near-singular normal matrix is refused, its weak direction named in words") {
  // Harmonics forced on a 12° pan range: r, sin r and sin 2r are nearly the same function there,
  // so the pan encoder's scale and harmonics trade against each other. The tilt spans 38° over
  // three targets, so the pan is the weak one, whatever the rounding.
  omni::testkit::SyntheticRig rig = noisy_rig();
  std::mt19937 rng(12);
  const auto targets = omni::testkit::place_targets(rig, {{0, 0}, {0, 15}, {0, 30}}, 2.0);
  std::vector<std::pair<double, double>> readings;
  for (double centre : {0.0, 15.0, 30.0})
    for (double dt : {-4.0, 0.0, 4.0})
      for (double dp : {-6.0, -3.0, 0.0, 3.0, 6.0}) readings.emplace_back(dp, centre + dt);
  const omni::InsideOutData data = omni::testkit::simulate_inside_out(rig, targets, readings, rng);
  omni::BundleOptions opt;
  opt.harmonics = omni::BundleOptions::Harmonics::Estimate;
  opt.keep_failed = true;
  const omni::Calibration cal = omni::calibrate_bundle_inside_out(data, opt);
  INFO("sigma inflation " << cal.quality.sigma_inflation << ": " << cal.quality.weakest_direction);
  for (const std::string& r : cal.quality.reasons) INFO("reason: " << r);
  REQUIRE(cal.quality.failed());
  bool named = false;
  for (const std::string& r : cal.quality.reasons) {
    named = named || (r.find("near singular") != std::string::npos &&
                      r.find("pan encoder") != std::string::npos);
  }
  CHECK(named);
  CHECK(cal.quality.sigma_inflation > opt.quality.max_sigma_inflation);
  // Without the harmonics the same data are fine.
  omni::BundleOptions fixed = fixed_harmonics();
  const omni::Calibration ok = omni::calibrate_bundle_inside_out(data, fixed);
  INFO("without harmonics: sigma inflation " << ok.quality.sigma_inflation << ": "
                                             << ok.quality.weakest_direction);
  CHECK(ok.quality.status == omni::CalibrationQuality::Status::kPassed);
}

TEST_CASE("noise that has not settled is refused, naming the component and what to give") {
  // Started at a third of the true repeatability, two rounds are not enough to reach it.
  const omni::testkit::SyntheticRig rig = noisy_rig();
  std::mt19937 rng(7);
  const omni::InsideOutData data = inside_out(rig, rng);
  omni::BundleOptions opt = fixed_harmonics();
  opt.max_rounds = 2;
  opt.keep_failed = true;
  const omni::Calibration cal = omni::calibrate_bundle_inside_out(data, opt);
  std::string reasons;
  for (const std::string& r : cal.quality.reasons) reasons += r + "\n";
  INFO("reasons: " << reasons);
  REQUIRE(cal.quality.failed());
  bool named = false;
  for (const std::string& r : cal.quality.reasons) {
    named = named || (r.find("noise estimates did not settle in 2 rounds") != std::string::npos &&
                      r.find("repeatability") != std::string::npos &&
                      r.find("--repeatability-deg") != std::string::npos);
  }
  CHECK(named);
  // With the default rounds the same data settle (the first test of this file passes on them).
  const omni::Calibration ok = omni::calibrate_bundle_inside_out(data, fixed_harmonics());
  CHECK(ok.quality.status == omni::CalibrationQuality::Status::kPassed);
  CHECK(ok.noise.rounds < omni::BundleOptions{}.max_rounds);
}
