// The circle grids' edge band follows the image's blur (docs/vision.md "Detection" step 3,
// docs/calibration.md "The band's width"), judged on rendered grids against the truth: the
// renderer's blur, and the exact images of the circle centres (the centroids corrected by their
// true perspective bias, so that only the detector's error is left).
#include <catch2/catch.hpp>

#include <cmath>

#include "core/common/error.hpp"
#include "core/sim/render.hpp"
#include "core/vision/centre_refine.hpp"
#include "core/vision/circle_bias.hpp"
#include "core/vision/circle_grid.hpp"
#include "tests/core/calibration/testkit/rendered_boards.hpp"

using namespace omni;

namespace {

const camera::Intrinsicsd kTruth{800, 805, 330, 236, -0.08, 0};

// The benchmark's grid (7×9 circles of 12 mm at 20 mm pitch) placed as the benchmark places it
// (testkit::draw_board_pose: 0.42–0.54 m, every circle inside the image), tilted by `tilt_deg`.
Rigid3d grid_view(const DotTarget& target, std::mt19937_64& rng, double tilt_deg) {
  return testkit::draw_board_pose(rng, kTruth, target.dots_in_target(), target.centre_in_target(),
                                  tilt_deg * M_PI / 180, 640, 480);
}

struct Run {
  double blur_px = 0;          ///< the measured blur, the mean over the views
  double blur_max_dev = 0;     ///< its largest deviation from the rendered blur
  double band_px = 0;          ///< the band used, the mean over the views (0: window centroid)
  size_t window_dots = 0;      ///< dots on the window's centroid, their window not holding the band
  Eigen::Vector2d mean{0, 0};  ///< mean error of the corrected centres [px]
  double rms = 0;              ///< their rms error [px]
  int n = 0;
};

// 8 views at `tilt_deg`, rendered with `blur_px` of blur and `noise` grey of noise, detected with
// `options`; the centres corrected by their true perspective bias against the truth.
Run run(double blur_px, double noise, const vision::CircleGridOptions& options,
        double tilt_deg = 35) {
  const DotTarget target = testkit::plain_circle_grid(7, 9, 0.02, 0.012);
  const vision::CircleGrid grid = testkit::circle_grid_of(target);
  sim::ImageFormation f;
  f.blur_sigma_px = blur_px;
  f.noise_sigma_grey = noise;
  Run r;
  double sq = 0;
  std::mt19937_64 rng(13);
  for (int v = 0; v < 8; ++v) {
    const Rigid3d cam_from_target = grid_view(target, rng, tilt_deg * (0.7 + 0.3 * (v % 2)));
    const auto img =
        sim::render(kTruth, 640, 480, {sim::PlanarObject{cam_from_target, target}}, f, 300 + v);
    const vision::CircleGridCentres c = vision::detect_circle_grid(img, grid, options);
    r.blur_px += c.edge_blur_px / 8;
    r.blur_max_dev = std::max(r.blur_max_dev, std::abs(c.edge_blur_px - blur_px));
    r.band_px += c.edge_band_px / 8;
    r.window_dots += c.window_centroid_dots;
    const auto tc = sim::true_dot_centres(kTruth, cam_from_target, target);
    std::vector<Eigen::Vector2d> truth_px;
    for (const vpImagePoint& p : tc) truth_px.emplace_back(p.get_u(), p.get_v());
    const std::vector<size_t> label = testkit::nearest_labels(c.centres_px, truth_px);
    for (size_t k = 0; k < c.centres_px.size(); ++k) {
      const Eigen::Vector3d x = target.dot_in_target(static_cast<int>(label[k]) / target.cols,
                                                     static_cast<int>(label[k]) % target.cols);
      const Eigen::Vector2d e =
          c.centres_px[k] -
          vision::centroid_bias_px(kTruth, cam_from_target, x, 0.5 * grid.diameter_m) -
          truth_px[label[k]];
      r.mean += e;
      sq += e.squaredNorm();
      ++r.n;
    }
  }
  r.mean /= r.n;
  r.rms = std::sqrt(sq / r.n);
  return r;
}

vision::CircleGridOptions band(double b) {
  vision::CircleGridOptions o;
  o.edge_band_px = b;
  return o;
}

}  // namespace

// (a) The blur is measured from the dots' edge profiles: the renderer's σ (0.6, 1.0, 1.5 px) to
// 0.03 px in every view, with 2 grey of noise (measured: 0.011 px at most).
TEST_CASE("circle grids: the edge blur is measured", "[circles][blur]") {
  for (double blur : {0.6, 1.0, 1.5}) {
    const Run r = run(blur, 2.0, {});
    WARN("rendered blur " << blur << " px: measured " << r.blur_px << " px (mean of 8 views), "
                          << "largest deviation " << r.blur_max_dev << " px");
    CHECK(r.blur_max_dev < 0.03);
  }
}

// (b) Beyond the blur the fixed 1.5 px band holds, it cuts the edge's tails and biases the centres;
// the band that follows the blur does not. Rendered without noise (the centres' error is then all
// bias) and with 2 grey (the bias and the noise together). Measured (rms without noise, with
// noise; px): at 1.0 px blur the fixed band 0.0091, 0.0106, the adaptive one (2.08 px, the centre
// fitted to its edge profile) 0.0010, 0.0050; at 1.2 px 0.0132, 0.0149 against (2.47 px) 0.0012,
// 0.0055; at 1.5 px 0.0207, 0.0218 against (3.06 px) 0.0015, 0.0062; mean errors of the adaptive
// band below 2e-4 px. (Before the renderer blurred the pixel's footprint and before the fit, the
// adaptive band gave 0.0035, 0.0067 at 1.0 px; the window's centroid then 0.0046, 0.0119 at 1.2 px,
// its mean 5e-4 px up the illumination gradient.)
TEST_CASE("circle grids: the band follows the blur, unbiased where the fixed band is not",
          "[circles][blur]") {
  for (double blur : {1.0, 1.2, 1.5}) {
    INFO("blur " << blur << " px");
    const Run adaptive = run(blur, 0.0, {}),
              fixed = run(blur, 0.0, band(vision::kCircleGridEdgeBandPx));
    const Run adaptive_noisy = run(blur, 2.0, {});
    const Run fixed_noisy = run(blur, 2.0, band(vision::kCircleGridEdgeBandPx));
    WARN("blur " << blur << " px: band " << adaptive.band_px << " px (0: window centroid); "
                 << "bias rms adaptive " << adaptive.rms << " px (mean "
                 << adaptive.mean.transpose() << "), fixed 1.5 px band " << fixed.rms
                 << " px; with noise " << adaptive_noisy.rms << " against " << fixed_noisy.rms);
    CHECK(adaptive.rms < 0.006);
    CHECK(adaptive.mean.norm() < 0.001);
    CHECK(fixed.rms > 2 * adaptive.rms);
    CHECK(adaptive_noisy.rms < fixed_noisy.rms);
    CHECK(adaptive.band_px > vision::kCircleGridEdgeBandPx);
    CHECK(adaptive.window_dots == 0);
  }
}

// (c) At the blur the fixed band was chosen for (0.6 px) the band is 1.5 px in every view, and the
// centre fitted to the band's edge profile (edge_band_centre) is less noisy than the band's
// centroid (a given band: refine_dot's own pass): measured 0.00399 against 0.00483 px rms with
// noise (before the fit and the renderer's blur in the coverage, 0.00470 against 0.00479).
TEST_CASE("circle grids at 0.6 px blur: the band as before, the fitted centre less noisy",
          "[circles][blur]") {
  const Run adaptive = run(0.6, 2.0, {}),
            fixed = run(0.6, 2.0, band(vision::kCircleGridEdgeBandPx));
  WARN("0.6 px blur: centres rms adaptive " << adaptive.rms << " px, fixed 1.5 px band "
                                            << fixed.rms << " px");
  CHECK(adaptive.band_px == vision::kCircleGridEdgeBandPx);
  CHECK(adaptive.rms < fixed.rms);
}

// The fallback is said: a detection that could not hold the edge names the window's centroid.
TEST_CASE("circle grids: the centre's method is reported", "[circles][blur]") {
  const DotTarget target = testkit::plain_circle_grid(7, 9, 0.02, 0.012);
  std::mt19937_64 rng(5);
  sim::ImageFormation f;
  f.blur_sigma_px = 2.5;  // σ 2.5 px with the pixel: a band of 5 px, beyond every window
  const auto img =
      sim::render(kTruth, 640, 480, {sim::PlanarObject{grid_view(target, rng, 30), target}}, f, 9);
  const vision::CircleGridCentres c =
      vision::detect_circle_grid(img, testkit::circle_grid_of(target));
  WARN(c.centre_method());
  CHECK(c.window_centroid_dots == c.centres_px.size());
  CHECK_THAT(c.centre_method(), Catch::Matchers::Contains("window centroid"));
  CHECK_THAT(c.centre_method(), Catch::Matchers::Contains("(blur 2."));
  vision::CircleGridOptions too_wide;
  too_wide.edge_band_px = 3;
  CHECK_THROWS_AS(vision::detect_circle_grid(img, testkit::circle_grid_of(target), too_wide),
                  InvalidArgument);
}
