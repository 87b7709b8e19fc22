// Dot-target detection, ordering and pose on rendered images, judged against the renderer's
// ground truth (true projected dot centres, true poses), never against the estimator itself.
#include <catch2/catch.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "core/common/error.hpp"
#include "core/sim/render.hpp"
#include "core/vision/dot_detector.hpp"
#include "tests/core/vision/fixtures.hpp"

using namespace omni;
using namespace omni::vision;
using omni::test::view;

namespace {

struct Result {
  TargetObservation obs;
  double centre_rms_px = 0;    ///< corrected centres vs true projected centres
  double centroid_rms_px = 0;  ///< uncorrected centroids vs true projected centres
  int wrong_order = 0;
};

Result run(const camera::Intrinsicsd& cam, unsigned w, unsigned h, const DotTarget& t,
           const Rigid3d& cam_from_target, uint64_t seed, const sim::ImageFormation& f = {},
           const std::vector<sim::PlanarObject>& extra = {}, const DetectOptions& opt = {}) {
  std::vector<sim::PlanarObject> objects{{cam_from_target, t}};
  objects.insert(objects.end(), extra.begin(), extra.end());
  const auto img = sim::render(cam, w, h, objects, f, seed);
  Result r;
  r.obs = detect_dot_target(img, cam, t, opt);
  const auto truth = sim::true_dot_centres(cam, cam_from_target, t);
  double s = 0, s0 = 0;
  for (size_t k = 0; k < r.obs.dot_index.size(); ++k) {
    const auto& tp = truth[r.obs.dot_index[k]];
    const Eigen::Vector2d tv(tp.get_u(), tp.get_v());
    const double e = (r.obs.centres_px[k] - tv).norm();
    s += e * e;
    s0 += (r.obs.centroids_px[k] - tv).squaredNorm();
    if (e > 2.0) ++r.wrong_order;
  }
  const double n = std::max<size_t>(1, r.obs.dot_index.size());
  r.centre_rms_px = std::sqrt(s / n);
  r.centroid_rms_px = std::sqrt(s0 / n);
  return r;
}

}  // namespace

// Rendered views (blur 0.6 px, noise 2 grey, gradient 0.15): all dots found and each given its
// true index, for distances 0.3–4 m, obliquity up to 60°, all four rotations (and between).
TEST_CASE("all dots found and ordered: 0.3-4 m, up to 60 deg, four rotations", "[dots]") {
  const DotTarget t;
  struct Case {
    double z, tilt_deg, axis_deg, spin_deg;
    bool wide;
  };
  // 0.3 m needs the wide lens: the 16 mm lens sees only ±53 mm there (the target is 120 mm).
  const Case cases[] = {
      {0.3, 0, 0, 0, true},       {0.3, 45, 30, 90, true},    {0.6, 60, 0, 0, false},
      {0.6, 60, 90, 180, false},  {1.0, 60, 45, 270, false},  {1.5, 0, 0, 90, false},
      {1.5, 30, 120, 180, false}, {2.0, 45, -60, 270, false}, {2.0, 10, 10, 37, false},
      {3.0, 50, 200, 135, false}, {4.0, 0, 0, 0, false},      {4.0, 60, 30, 90, false},
      {4.0, 45, 80, 180, false},  {4.0, 30, 0, 270, false}};
  uint64_t seed = 100;
  for (const auto& cs : cases) {
    const auto cam = cs.wide ? test::wide_camera() : test::paper_camera();
    const double d2r = M_PI / 180;
    const Rigid3d pose = view(t, cs.z, cs.tilt_deg * d2r, cs.axis_deg * d2r, cs.spin_deg * d2r);
    INFO("z " << cs.z << " m, tilt " << cs.tilt_deg << " deg, spin " << cs.spin_deg << " deg");
    Result r;
    REQUIRE_NOTHROW(r = run(cam, test::kPaperWidth, test::kPaperHeight, t, pose, ++seed));
    CHECK(r.obs.dots_used == 49);
    CHECK(r.wrong_order == 0);
    // Far and oblique dots are 11 × 5 px: their centres are noisier but still sub-0.05 px.
    CHECK(r.centre_rms_px < 0.05);
  }
}

TEST_CASE("reference view at 1.5 m: all 49 dots, ordered, centre rms <= 0.02 px", "[dots]") {
  const auto cam = test::paper_camera();
  const DotTarget t;
  const Rigid3d pose = view(t, 1.5, 0.35, 0.3, 0.2, 0.01, -0.02);
  const Result r = run(cam, test::kPaperWidth, test::kPaperHeight, t, pose, 11);
  CHECK(r.obs.dots_used == 49);
  CHECK(r.wrong_order == 0);
  WARN("1.5 m: centre rms " << r.centre_rms_px << " px, uncorrected centroid rms "
                            << r.centroid_rms_px << " px, reproj rms "
                            << r.obs.reprojection_rms_px);
  CHECK(r.centre_rms_px <= 0.02);
}

// The centre from the dot's edge band (RefineOptions::edge_band_px, docs/vision.md "Detection"
// step 3): against the window's centroid on the same images, less noise and no bias.
TEST_CASE("the edge-band centre: half the window centroid's error, unbiased", "[dots][band]") {
  const auto cam = test::paper_camera();
  const DotTarget t;
  DetectOptions window;
  window.refine.edge_band_px = 0;
  DetectOptions band_options;
  band_options.refine.edge_band_px = kCircleGridEdgeBandPx;
  double s_band = 0, s_window = 0;
  for (int k = 0; k < 4; ++k) {
    const Rigid3d pose = view(t, 1.5 + 0.15 * k, 0.35 - 0.2 * k, 0.3, 0.2 * k, 0.01, -0.02);
    const Result band =
        run(cam, test::kPaperWidth, test::kPaperHeight, t, pose, 40 + k, {}, {}, band_options);
    const Result win =
        run(cam, test::kPaperWidth, test::kPaperHeight, t, pose, 40 + k, {}, {}, window);
    REQUIRE(band.obs.dots_used == 49);
    REQUIRE(win.obs.dots_used == 49);
    s_band += band.centre_rms_px * band.centre_rms_px;
    s_window += win.centre_rms_px * win.centre_rms_px;
  }
  const double rms_band = std::sqrt(s_band / 4), rms_window = std::sqrt(s_window / 4);
  WARN("centre rms over 4 views: edge band " << rms_band << " px, window " << rms_window << " px");
  CHECK(rms_band < 0.7 * rms_window);
  // Without noise what is left is the bias: far below the noise's share.
  sim::ImageFormation clean;
  clean.noise_sigma_grey = 0;
  const Result r0 = run(cam, test::kPaperWidth, test::kPaperHeight, t,
                        view(t, 1.5, 0.35, 0.3, 0.2, 0.01, -0.02), 40, clean, {}, band_options);
  WARN("without noise: edge band centre rms " << r0.centre_rms_px << " px");
  CHECK(r0.centre_rms_px < 0.003);
  // The band must fit inside the window's margin.
  RefineOptions bad;
  bad.edge_band_px = bad.margin_px + 0.1;
  CHECK_THROWS_AS(bad.check(), InvalidArgument);
  bad.edge_band_px = -1;
  CHECK_THROWS_AS(bad.check(), InvalidArgument);
}

namespace {

// An object laid on the target's face, `lift_m` towards the camera, centred at target (x, y).
sim::PlanarObject on_target(const Rigid3d& cam_from_target, double x_m, double y_m,
                            const sim::FlatPatch& patch, double lift_m = 0.0005) {
  Rigid3d local = Rigid3d::Identity();
  local.translation() = Eigen::Vector3d(x_m, y_m, -lift_m);  // target z points into the board
  return {cam_from_target * local, patch};
}

// Position error of the target reference point and rotation error, truth vs estimate.
Eigen::Matrix<double, 6, 1> pose_error(const Rigid3d& est, const Rigid3d& truth) {
  Eigen::Matrix<double, 6, 1> e;
  e.head<3>() = est.translation() - truth.translation();
  const Eigen::AngleAxisd aa(est.linear() * truth.linear().transpose());
  e.tail<3>() = aa.angle() * aa.axis();
  return e;
}

}  // namespace

TEST_CASE("a half-occluded dot is rejected, the rest measured as before", "[dots][occlusion]") {
  const auto cam = test::paper_camera();
  const DotTarget t;
  const Rigid3d pose = view(t, 1.5, 0.3, 1.0, 0.4);
  sim::ImageFormation f;
  // A white card over the right half of dot (3, 3), another hiding row 5 entirely.
  sim::FlatPatch half{0.0035, 0.009, f.white, false};
  sim::FlatPatch bar{0.11, 0.01, f.white, false};
  const std::vector<sim::PlanarObject> extra{
      on_target(pose, 3 * t.pitch_m + 0.00175, 3 * t.pitch_m, half),
      on_target(pose, 3 * t.pitch_m, 5 * t.pitch_m, bar)};
  const Result r = run(cam, test::kPaperWidth, test::kPaperHeight, t, pose, 5, f, extra);
  const auto used = [&](int idx) {
    return std::find(r.obs.dot_index.begin(), r.obs.dot_index.end(), idx) != r.obs.dot_index.end();
  };
  CHECK_FALSE(used(t.index(3, 3)));
  for (int c = 0; c < t.cols; ++c) CHECK_FALSE(used(t.index(5, c)));
  CHECK(r.obs.dots_used == 49 - 1 - 7);
  CHECK(r.wrong_order == 0);
  CHECK(r.centre_rms_px <= 0.02);
}

TEST_CASE("stray blobs on and off the board are ignored", "[dots][stray]") {
  const auto cam = test::paper_camera();
  const DotTarget t;
  const Rigid3d pose = view(t, 1.5, 0.4, -0.5, 2.0);
  sim::ImageFormation f;
  const sim::FlatPatch blob{0.006, 0.006, f.black, true};
  const sim::FlatPatch big{0.009, 0.007, f.black, true};
  const std::vector<sim::PlanarObject> extra{
      on_target(pose, 3.5 * t.pitch_m, 2.5 * t.pitch_m, blob),    // between four dots
      on_target(pose, -0.011, 4 * t.pitch_m, blob),               // on the margin, in line
      on_target(pose, 7 * t.pitch_m + 0.01, 6 * t.pitch_m, big),  // beyond the board, in line
      on_target(pose, 0.25, 0.1, big)};                           // elsewhere in the scene
  const Result r = run(cam, test::kPaperWidth, test::kPaperHeight, t, pose, 6, f, extra);
  CHECK(r.obs.dots_used == 49);
  CHECK(r.wrong_order == 0);
  CHECK(r.centre_rms_px <= 0.02);
}

TEST_CASE("a mirrored view is refused, not guessed", "[dots][mirror]") {
  const auto cam = test::paper_camera();
  const DotTarget t;
  // Seen from behind (the pattern shows through, as a mirror image would): target z towards us.
  const Rigid3d pose = view(t, 1.5, M_PI - 0.2, 0.0, 0.3);
  const auto img = sim::render(cam, test::kPaperWidth, test::kPaperHeight, {{pose, t}}, {}, 3);
  try {
    detect_dot_target(img, cam, t);
    FAIL("a mirrored view was accepted");
  } catch (const NotVisibleError& e) {
    CHECK_THAT(e.what(), Catch::Matchers::Contains("mirrored"));
  }
}

TEST_CASE("an occluded cue dot makes the orientation unknowable: refused", "[dots][cue]") {
  const auto cam = test::paper_camera();
  const DotTarget t;
  const Rigid3d pose = view(t, 1.5, 0.2, 0.0, 0.0);
  sim::ImageFormation f;
  const sim::FlatPatch card{0.012, 0.012, f.white, false};
  const auto img = sim::render(cam, test::kPaperWidth, test::kPaperHeight,
                               {{pose, t}, on_target(pose, 2 * t.pitch_m, 0, card)}, f, 3);
  try {
    detect_dot_target(img, cam, t);
    FAIL("a view with an incomplete cue was accepted");
  } catch (const NotVisibleError& e) {
    CHECK_THAT(e.what(), Catch::Matchers::Contains("cue"));
  }
}

TEST_CASE("no target in view: NotVisibleError naming the cause", "[dots][bad]") {
  const auto cam = test::paper_camera();
  const DotTarget t;
  const auto empty = sim::render(cam, 640, 480, {}, {}, 1);
  CHECK_THROWS_AS(detect_dot_target(empty, cam, t), NotVisibleError);
  // A checkerboard is not a dot target either.
  Rigid3d board = Rigid3d::Identity();
  board.translation() = Eigen::Vector3d(-0.1, -0.06, 1.5);
  const auto cb =
      sim::render(cam, test::kPaperWidth, test::kPaperHeight, {{board, Checkerboard{}}}, {}, 1);
  CHECK_THROWS_AS(detect_dot_target(cb, cam, t), NotVisibleError);
  CHECK_THROWS_AS(detect_dot_target(vpImage<unsigned char>(), cam, t), InvalidArgument);
}

TEST_CASE("pose errors are consistent with the reported covariance", "[dots][covariance]") {
  // Same pose, independent noise: the normalised errors eᵀΣ⁻¹e follow χ²(6) if Σ is right.
  // Their mean over N renders is 6 ± √(12/N); the bound is ±4 standard errors of that mean.
  const auto cam = test::paper_camera();
  const DotTarget t;
  const Rigid3d pose = view(t, 1.5, 0.5, 0.7, 0.9, 0.02, 0.01);
  const int n = 30;
  double sum = 0;
  double rms_ref = 0, rms_p4p = 0;
  for (int i = 0; i < n; ++i) {
    const auto img =
        sim::render(cam, test::kPaperWidth, test::kPaperHeight, {{pose, t}}, {}, 1000 + i);
    const auto obs = detect_dot_target(img, cam, t);
    const Eigen::Matrix<double, 6, 1> e = pose_error(obs.cam_from_target, pose);
    sum += e.dot(obs.pose_covariance.inverse() * e);
    rms_ref +=
        (obs.cam_from_target * t.reference_point_in_target - pose * t.reference_point_in_target)
            .squaredNorm();
    if (i < 12) {
      DetectOptions p4p;
      p4p.pose.method = PoseOptions::Method::kCornerP4P;
      const auto o4 = detect_dot_target(img, cam, t, p4p);
      CHECK(o4.dots_used == 4);
      rms_p4p +=
          (o4.cam_from_target * t.reference_point_in_target - pose * t.reference_point_in_target)
              .squaredNorm();
    }
  }
  const double mean = sum / n;
  WARN("mean normalised pose error " << mean << " (chi2(6): 6); reference point rms: all dots "
                                     << 1e6 * std::sqrt(rms_ref / n) << " um, four corners (P4P) "
                                     << 1e6 * std::sqrt(rms_p4p / 12) << " um");
  CHECK(mean > 6 - 4 * std::sqrt(12.0 / n));
  CHECK(mean < 6 + 4 * std::sqrt(12.0 / n));
  // The seed's four corner dots are worse than all 49 (2.1-2.3x in the pre-study,
  // docs/simulation.md).
  CHECK(std::sqrt(rms_p4p / 12) > 1.3 * std::sqrt(rms_ref / n));
}

TEST_CASE("a target partly out of the frame: the visible dots, correctly ordered", "[dots][edge]") {
  const auto cam = test::paper_camera();
  const DotTarget t;
  // At 1.0 m the 16 mm lens sees ±178 mm × ±134 mm; shift the target so that columns 5-6 (or,
  // in the other case, rows 5-6) leave the image on the right (bottom); the cue stays in view.
  for (const auto& shift : {Eigen::Vector2d(0.16, 0.0), Eigen::Vector2d(0.0, 0.12)}) {
    const Rigid3d pose = view(t, 1.0, 0.2, 0.4, 0.0, shift.x(), shift.y());
    const auto truth = sim::true_dot_centres(cam, pose, t);
    int inside = 0;
    for (const auto& p : truth)
      inside += p.get_u() > 30 && p.get_u() < test::kPaperWidth - 30 && p.get_v() > 30 &&
                p.get_v() < test::kPaperHeight - 30;
    INFO("shift " << shift.transpose() << ", dots well inside the image: " << inside);
    REQUIRE(inside < 49);
    const Result r = run(cam, test::kPaperWidth, test::kPaperHeight, t, pose, 21);
    CHECK(r.obs.dots_used >= inside);
    CHECK(r.wrong_order == 0);
    CHECK(r.centre_rms_px <= 0.02);
  }
}
