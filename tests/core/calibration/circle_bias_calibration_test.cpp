// The perspective-bias correction of circle centres judged against the truth: circle grids
// rendered at 45° obliquity through a known camera, found and refined by the project's
// detection, calibrated with the correction iterated on the current model (calibrate_intrinsics).
// The corrected centres are checked against the true images of the circle centres, and the
// iterated intrinsics against the calibration from the centroids corrected by their true bias
// (what a perfect correction gives) and against the true camera.
#include <catch2/catch.hpp>

#include <cmath>

#include "core/calibration/intrinsics.hpp"
#include "core/sim/render.hpp"
#include "core/vision/circle_bias.hpp"
#include "core/vision/circle_grid.hpp"
#include "tests/core/calibration/testkit/rendered_boards.hpp"

using namespace omni;

namespace {

// A 7×9 grid of 12 mm dots at 20 mm pitch, drawn without a cue.
DotTarget plain_grid() { return testkit::plain_circle_grid(7, 9, 0.02, 0.012); }

using testkit::circle_grid_of;

// The index of the true image of a circle centre nearest a detected centre: the dot it belongs to.
size_t nearest(const std::vector<vpImagePoint>& truth, const Eigen::Vector2d& m) {
  size_t best = 0;
  for (size_t l = 1; l < truth.size(); ++l) {
    if (std::hypot(truth[l].get_u() - m.x(), truth[l].get_v() - m.y()) <
        std::hypot(truth[best].get_u() - m.x(), truth[best].get_v() - m.y()))
      best = l;
  }
  return best;
}

}  // namespace

TEST_CASE("circle grids at 45 degrees: the iterated bias correction is the true one",
          "[intrinsics][circles]") {
  const camera::Intrinsicsd truth{800, 805, 330, 236, -0.08, 0};
  const DotTarget target = plain_grid();
  const vision::CircleGrid grid = circle_grid_of(target);
  const double radius_m = 0.5 * grid.diameter_m;
  const Eigen::Vector3d centre(0.08, 0.06, 0);
  // Per view: the detected centroids (labelled by the target's own dot, matched to the nearest
  // true centre, so that the truth's poses hold), the true images and the true biases.
  std::vector<IntrinsicsView> views, oracle;
  std::vector<std::vector<Eigen::Vector2d>> true_px;
  double raw_sq = 0;
  int n = 0;
  for (int v = 0; v < 8; ++v) {
    const double phi = v * M_PI / 4;
    const Eigen::Vector3d axis(std::cos(phi), std::sin(phi), 0);
    const Eigen::Matrix3d r =
        Eigen::AngleAxisd(45 * M_PI / 180, axis).toRotationMatrix() *
        Eigen::AngleAxisd(0.3 * v, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const Eigen::Vector3d at(0.03 * std::cos(2 * phi), 0.02 * std::sin(3 * phi), 0.42);
    const Rigid3d cam_from_target = make_rigid<double>(r, at - r * centre);
    const sim::PlanarObject o{cam_from_target, target};
    const auto img = sim::render(truth, 640, 480, {o}, sim::ImageFormation{}, 100 + v);
    INFO("view " << v);
    const vision::CircleGridCentres c = vision::detect_circle_grid(img, grid);
    const auto tc = sim::true_dot_centres(truth, cam_from_target, target);
    IntrinsicsView iv, ov;
    iv.name = ov.name = "view" + std::to_string(v);
    iv.circle_radius_m = radius_m;
    std::vector<Eigen::Vector2d> tv;
    for (const Eigen::Vector2d& m : c.centres_px) {
      const size_t best = nearest(tc, m);
      const Eigen::Vector3d x = target.dot_in_target(static_cast<int>(best) / target.cols,
                                                     static_cast<int>(best) % target.cols);
      const Eigen::Vector2d t(tc[best].get_u(), tc[best].get_v());
      iv.points.push_back(x);
      iv.pixels.push_back(m);
      ov.points.push_back(x);
      ov.pixels.push_back(m - vision::centroid_bias_px(truth, cam_from_target, x, radius_m));
      tv.push_back(t);
      raw_sq += (m - t).squaredNorm();
      ++n;
    }
    views.push_back(iv);
    oracle.push_back(ov);
    true_px.push_back(tv);
  }
  const IntrinsicsResult ours = calibrate_intrinsics(views, 640, 480);
  const IntrinsicsResult perfect = calibrate_intrinsics(oracle, 640, 480);
  // 1. The corrected centres are the true images of the centres, to the detector's own error.
  double cor_sq = 0;
  for (size_t v = 0; v < views.size(); ++v)
    for (size_t k = 0; k < true_px[v].size(); ++k)
      cor_sq += (ours.corrected_pixels[v][k] - true_px[v][k]).squaredNorm();
  const double raw_rms = std::sqrt(raw_sq / n), cor_rms = std::sqrt(cor_sq / n);
  WARN("centres vs the true images of the circle centres: centroids "
       << raw_rms << " px rms, corrected " << cor_rms << " px rms");
  CHECK(raw_rms > 0.05);  // the bias is there to correct
  CHECK(cor_rms < 0.2 * raw_rms);
  REQUIRE(ours.bias_round_change_px.size() >= 2);
  CHECK(ours.bias_round_change_px.back() < 1e-4);
  // 2. The iteration on the estimated model lands where the true correction does; 3. both near
  // the true camera (the detector's remaining ~0.006 px systematic error, not the bias, is what
  // separates them from it at this noise level: see docs/calibration.md "Circle centres").
  const double t[5] = {truth.px, truth.py, truth.u0, truth.v0, truth.kud};
  const double o[5] = {ours.camera.px, ours.camera.py, ours.camera.u0, ours.camera.v0,
                       ours.camera.kud};
  const double p[5] = {perfect.camera.px, perfect.camera.py, perfect.camera.u0, perfect.camera.v0,
                       perfect.camera.kud};
  const double limit[5] = {0.5, 0.5, 0.2, 0.2, 2e-3};
  const char* names[5] = {"px", "py", "u0", "v0", "kud"};
  for (int i = 0; i < 5; ++i) {
    const double s = std::sqrt(ours.covariance(i, i));
    WARN(names[i] << ": truth " << t[i] << ", iterated " << o[i] << ", true correction " << p[i]
                  << ", sigma " << s);
    CHECK(std::abs(o[i] - p[i]) < 0.1 * s);
    CHECK(std::abs(o[i] - t[i]) < limit[i]);
  }
}

// Issue 13, at strong foreshortening: the refinement's background ring, scaled with each dot's
// ellipse, reaches the blurred edges of the neighbouring dots and the board's edge along the tilt
// (docs/calibration.md "Circle grids against OpenCV and ViSP, by obliquity"). Two grids (the
// benchmark's 7×9 of 12 mm at 20 mm, and 6×8 of 10 mm at 16 mm), 8 views each at 50–66°, other
// angles and poses than the benchmark's: every corrected centre within 0.1 px of the true image
// of its circle's centre, the calibration within 0.5 px of the true focal lengths and 0.3 px of
// the principal point. Before the ring's robust fit (centre_refine.cpp): worst centres 0.91 and
// 1.27 px off, focal lengths 3.6 and 11.4 px, principal points 1.2 and 2.8 px.
TEST_CASE("circle grids at 50-66 degrees: no outlying centres, intrinsics near the truth",
          "[intrinsics][circles]") {
  const camera::Intrinsicsd truth{780, 784, 322, 241, -0.05, 0};
  struct GridCase {
    int rows, cols;
    double pitch_m, diameter_m;
  };
  for (const GridCase& gc : {GridCase{7, 9, 0.020, 0.012}, GridCase{6, 8, 0.016, 0.010}}) {
    DotTarget target = plain_grid();
    target.rows = gc.rows;
    target.cols = gc.cols;
    target.pitch_m = gc.pitch_m;
    target.dot_diameter_m = target.cue_dot_diameter_m = gc.diameter_m;
    target.margin_m = gc.pitch_m;
    const vision::CircleGrid grid = circle_grid_of(target);
    const double radius_m = 0.5 * grid.diameter_m;
    const Eigen::Vector3d centre = target.centre_in_target();
    INFO("grid " << gc.rows << "x" << gc.cols << ", pitch " << gc.pitch_m << " m");
    std::vector<IntrinsicsView> views;
    std::vector<std::vector<Eigen::Vector2d>> true_px;
    for (int v = 0; v < 8; ++v) {
      const double tilt_deg = 50 + 16.0 * v / 7;
      const double phi = 0.4 + v * 2 * M_PI / 8;
      const Eigen::Vector3d axis(std::cos(phi), std::sin(phi), 0);
      const Eigen::Matrix3d r =
          Eigen::AngleAxisd(tilt_deg * M_PI / 180, axis).toRotationMatrix() *
          Eigen::AngleAxisd(0.2 * (v % 3) - 0.2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      const Eigen::Vector3d at(0.02 * std::cos(3 * phi), 0.015 * std::sin(2 * phi),
                               0.38 * gc.pitch_m / 0.02 + 0.01 * (v % 2));
      const Rigid3d cam_from_target = make_rigid<double>(r, at - r * centre);
      const auto img = sim::render(truth, 640, 480, {sim::PlanarObject{cam_from_target, target}},
                                   sim::ImageFormation{}, 200 + v);
      INFO("view " << v << ", tilt " << tilt_deg << " deg");
      vision::CircleGridCentres c;
      REQUIRE_NOTHROW(c = vision::detect_circle_grid(img, grid));
      const auto tc = sim::true_dot_centres(truth, cam_from_target, target);
      IntrinsicsView iv;
      iv.name = "view" + std::to_string(v);
      iv.circle_radius_m = radius_m;
      std::vector<Eigen::Vector2d> tv;
      for (const Eigen::Vector2d& m : c.centres_px) {
        const size_t best = nearest(tc, m);
        iv.points.push_back(target.dot_in_target(static_cast<int>(best) / target.cols,
                                                 static_cast<int>(best) % target.cols));
        iv.pixels.push_back(m);
        tv.emplace_back(tc[best].get_u(), tc[best].get_v());
      }
      views.push_back(iv);
      true_px.push_back(tv);
    }
    const IntrinsicsResult ours = calibrate_intrinsics(views, 640, 480);
    double worst = 0, sq = 0;
    int n = 0;
    for (size_t v = 0; v < views.size(); ++v) {
      for (size_t k = 0; k < true_px[v].size(); ++k) {
        const double e = (ours.corrected_pixels[v][k] - true_px[v][k]).norm();
        worst = std::max(worst, e);
        sq += e * e;
        ++n;
      }
    }
    const double focal = std::hypot(ours.camera.px - truth.px, ours.camera.py - truth.py);
    const double pp = std::hypot(ours.camera.u0 - truth.u0, ours.camera.v0 - truth.v0);
    WARN("corrected centres vs the truth: rms "
         << std::sqrt(sq / n) << " px, worst " << worst << " px; px " << ours.camera.px << " py "
         << ours.camera.py << " u0 " << ours.camera.u0 << " v0 " << ours.camera.v0);
    CHECK(worst < 0.1);
    CHECK(focal < 0.5);
    CHECK(pp < 0.3);
  }
}
