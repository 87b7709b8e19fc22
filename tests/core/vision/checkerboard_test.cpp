// Checkerboard corners and board pose on rendered aux-camera images (reference rig camera model,
// board at ≈ 1 m), against the true projected corners and the true pose.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <ctime>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "core/common/error.hpp"
#include "core/sim/render.hpp"
#include "core/vision/checkerboard_detect.hpp"
#include "core/vision/circle_bias.hpp"
#include "tests/core/vision/fixtures.hpp"

using namespace omni;
using namespace omni::vision;

namespace {

double cpu_ms() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

double corner_rms(const BoardObservation& o, const camera::Intrinsicsd& cam, const Checkerboard& b,
                  const Rigid3d& T, double& worst) {
  const auto X = b.corners_in_board();
  double s = 0;
  worst = 0;
  for (size_t k = 0; k < X.size(); ++k) {
    const double e = (o.corners_px[k] - cam.project(T * X[k])).norm();
    s += e * e;
    worst = std::max(worst, e);
  }
  return std::sqrt(s / X.size());
}

}  // namespace

TEST_CASE("checkerboard corners ordered and sub-pixel, board pose close to truth", "[board]") {
  const auto cam = test::paper_camera();
  const Checkerboard b;
  const double d2r = M_PI / 180;
  struct Case {
    double z, tilt, axis, spin;
  };
  const Case cases[] = {
      {1.0, 0, 0, 0}, {1.0, 40, 20, 0}, {1.1, 30, 100, 180}, {1.3, 45, -30, 175}, {1.6, 20, 60, 8}};
  uint64_t seed = 1;
  for (const auto& cs : cases) {
    INFO("z " << cs.z << " tilt " << cs.tilt << " spin " << cs.spin);
    const Rigid3d T = test::view(b, cs.z, cs.tilt * d2r, cs.axis * d2r, cs.spin * d2r);
    const auto img = sim::render(cam, test::kPaperWidth, test::kPaperHeight, {{T, b}}, {}, ++seed);
    const double t0 = cpu_ms();
    const BoardObservation o = detect_checkerboard(img, cam, b);
    const double ms = cpu_ms() - t0;
    double worst = 0;
    const double rms = corner_rms(o, cam, b, T, worst);
    WARN("board z " << cs.z << " tilt " << cs.tilt << ": corner rms " << rms << " px, worst "
                    << worst << " px, cold " << ms << " ms (thread CPU)");
    CHECK(worst < 0.5);  // every corner is the right one (squares are > 100 px)
    CHECK(rms < 0.1);
    CHECK(o.reprojection_rms_px < 0.1);
    // Pose: the board centre within a few σ of the reported covariance.
    const Eigen::Vector3d dt = o.cam_from_board.translation() - T.translation();
    const Eigen::Matrix3d cov_t = o.pose_covariance.topLeftCorner<3, 3>();
    CHECK(std::sqrt(dt.dot(cov_t.inverse() * dt)) < 6.0);
    CHECK(dt.norm() < 0.001);
  }
}

TEST_CASE("checkerboard fast path from the previous corners", "[board][fast]") {
  const auto cam = test::paper_camera();
  const Checkerboard b;
  const Rigid3d T0 = test::view(b, 1.0, 0.5, 0.3, 0.1);
  const auto img0 = sim::render(cam, test::kPaperWidth, test::kPaperHeight, {{T0, b}}, {}, 3);
  const BoardObservation o0 = detect_checkerboard(img0, cam, b);
  CHECK_FALSE(o0.fast_path);
  // 1° turn: corners move by up to ~15 px, well within a third of a 180 px square.
  const Rigid3d T1 = test::view(b, 1.0, 0.5, 0.3, 0.1 + 0.0175);
  const auto img1 = sim::render(cam, test::kPaperWidth, test::kPaperHeight, {{T1, b}}, {}, 4);
  const double t0 = cpu_ms();
  const BoardObservation o1 = detect_checkerboard(img1, cam, b, {}, &o0.corners_px);
  const double ms = cpu_ms() - t0;
  WARN("checkerboard fast path " << ms << " ms (thread CPU)");
  CHECK(o1.fast_path);
  double worst = 0;
  CHECK(corner_rms(o1, cam, b, T1, worst) < 0.1);
  CHECK(worst < 0.5);
  // A large jump: the fast path refuses and the cold search answers.
  const Rigid3d T2 = test::view(b, 1.2, 0.2, 1.3, 1.0);
  const auto img2 = sim::render(cam, test::kPaperWidth, test::kPaperHeight, {{T2, b}}, {}, 5);
  const BoardObservation o2 = detect_checkerboard(img2, cam, b, {}, &o1.corners_px);
  CHECK_FALSE(o2.fast_path);
  CHECK(corner_rms(o2, cam, b, T2, worst) < 0.1);
}

TEST_CASE("checkerboard bad input: none in view, ambiguous board", "[board][bad]") {
  const auto cam = test::paper_camera();
  const Checkerboard b;
  const auto blank = sim::render(cam, 800, 600, {}, {}, 1);
  CHECK_THROWS_AS(detect_checkerboard(blank, cam, b), NotVisibleError);
  Checkerboard square_board;
  square_board.inner_cols = 7;
  square_board.inner_rows = 7;
  CHECK_THROWS_AS(detect_checkerboard(blank, cam, square_board), InvalidArgument);
  CHECK_THROWS_AS(detect_checkerboard(vpImage<unsigned char>(), cam, b), InvalidArgument);
}

// Pixel locking (docs/vision.md "Checkerboard"): the corners' mean error as a function of the
// true corner's sub-pixel phase (frac(u) for the u error, frac(v) for the v error, 8 bins), on
// rendered VGA boards (9×6, 20 mm squares at 0.42–0.55 m: squares ≈ 30–38 px, window 9–11 px),
// tilts 0–60°, half the views with the edges along the pixel rows (the worst case), noise 2 grey.
// Measured (23–24 views): cornerSubPix's worst bin 0.031 px at blur 0.6 and 0.016 px at 1.1,
// the unbiased refinement's 0.0020 / 0.0025 px (a bin mean's own scatter ≈ 0.0008 px). The
// bound 0.004 px is a seventh of the aux cameras' corner noise on rig 9 (0.028 px).
TEST_CASE("unbiased corners: no pixel locking at blur 0.6 and 1.1 px, cornerSubPix's is beyond",
          "[board][bias]") {
  const camera::Intrinsicsd cam{800, 800.5, 321, 243, -0.08, 0.0803};
  Checkerboard b;
  b.square_m = 0.02;
  b.margin_m = 0.01;
  constexpr int kBins = 8;
  constexpr double kBound = 0.004;
  const double d2r = M_PI / 180;
  const double tilts[] = {0, 25, 45, 60};
  for (const double blur : {0.6, 1.1}) {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> unit(0, 1);
    double sum[2][kBins] = {}, count[2][kBins] = {}, ms[2] = {}, sq_err[2] = {};
    int views = 0;
    for (int v = 0; v < 24; ++v) {
      const double spin = v % 2 == 0 ? (unit(rng) - 0.5) * 0.02 : (unit(rng) - 0.5) * 2 * M_PI;
      const double z = 0.42 + 0.13 * unit(rng);
      Rigid3d T = test::view(b, z, tilts[v % 4] * d2r, unit(rng) * 2 * M_PI, spin);
      T.translation().x() += (unit(rng) - 0.5) * 0.01;
      T.translation().y() += (unit(rng) - 0.5) * 0.01;
      sim::ImageFormation form;
      form.blur_sigma_px = blur;
      form.gradient = 0.03;
      const auto img = sim::render(cam, 640, 480, {{T, b}}, form, 1000 + v);
      std::vector<Eigen::Vector2d> truth;
      bool inside = true;
      for (const auto& X : b.corners_in_board()) {
        truth.push_back(cam.project(T * X));
        inside = inside && truth.back().x() > 30 && truth.back().x() < 610 &&
                 truth.back().y() > 30 && truth.back().y() < 450;
      }
      if (!inside) continue;
      BoardCorners found[2];
      double t[2];
      try {  // a steep view the search misses (findChessboardCorners) is not this test's subject
        for (int m = 0; m < 2; ++m) {
          CheckerboardOptions opt;
          opt.refinement = m == 0 ? CornerRefinement::kOpenCV : CornerRefinement::kUnbiased;
          const double t0 = cpu_ms();
          found[m] = detect_checkerboard_corners(img, b, opt);
          t[m] = cpu_ms() - t0;
        }
      } catch (const NotVisibleError&) {
        continue;
      }
      ++views;
      for (int m = 0; m < 2; ++m) {
        ms[m] += t[m];
        REQUIRE(found[m].corners_px.size() == truth.size());
        for (size_t k = 0; k < truth.size(); ++k) {
          const Eigen::Vector2d e = found[m].corners_px[k] - truth[k];
          REQUIRE(e.norm() < 0.5);  // the right corner
          sq_err[m] += e.squaredNorm();
          for (int d = 0; d < 2; ++d) {
            const double phase = truth[k][d] - std::floor(truth[k][d]);
            const int bin = std::min(kBins - 1, static_cast<int>(phase * kBins));
            sum[m][bin] += e[d];
            count[m][bin] += 1;
          }
        }
      }
    }
    REQUIRE(views >= 16);
    double worst[2] = {0, 0};
    for (int m = 0; m < 2; ++m)
      for (int bin = 0; bin < kBins; ++bin) {
        REQUIRE(count[m][bin] > 50);
        worst[m] = std::max(worst[m], std::abs(sum[m][bin] / count[m][bin]));
      }
    const double n = 2.0 * views * b.num_corners();
    WARN("blur " << blur << " px, " << views << " views: worst phase-bin mean error cornerSubPix "
                 << worst[0] << " px, unbiased " << worst[1] << " px; rms per coordinate "
                 << std::sqrt(sq_err[0] / n) << " / " << std::sqrt(sq_err[1] / n)
                 << " px; detection " << ms[0] / views << " / " << ms[1] / views
                 << " ms per image (thread CPU)");
    CHECK(worst[1] < kBound);
    CHECK(worst[0] > 3 * kBound);  // the fix matters: OpenCV's corners are locked beyond it
  }
}

// The OpenCV mode is OpenCV's corners (what `calibrate intrinsics` uses, docs/calibration.md):
// on a VGA image (searched at full resolution) kOpenCV gives exactly cv::findChessboardCorners
// + cv::cornerSubPix with the same flags, window and criteria, up to the corners' order.
TEST_CASE("kOpenCV corners are cornerSubPix's exactly", "[board][opencv]") {
  const camera::Intrinsicsd cam{800, 800.5, 321, 243, -0.08, 0.0803};
  Checkerboard b;
  b.square_m = 0.02;
  b.margin_m = 0.01;
  const Rigid3d T = test::view(b, 0.5, 0.4, 0.7, 0.2);
  const auto img = sim::render(cam, 640, 480, {{T, b}}, {}, 11);
  CheckerboardOptions opt;
  opt.refinement = CornerRefinement::kOpenCV;
  const BoardCorners ours = detect_checkerboard_corners(img, b, opt);
  const cv::Mat m(480, 640, CV_8UC1, const_cast<unsigned char*>(img.bitmap));
  std::vector<cv::Point2f> c;
  REQUIRE(cv::findChessboardCorners(
      m, cv::Size(b.inner_cols, b.inner_rows), c,
      cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_FAST_CHECK));
  double sq = 0;
  for (int i = 0; i < b.inner_rows; ++i)
    for (int j = 0; j + 1 < b.inner_cols; ++j)
      sq += std::hypot(c[i * b.inner_cols + j].x - c[i * b.inner_cols + j + 1].x,
                       c[i * b.inner_cols + j].y - c[i * b.inner_cols + j + 1].y);
  sq /= b.inner_rows * (b.inner_cols - 1);
  const int win = std::clamp(static_cast<int>(0.3 * sq), 2, 11);
  cv::cornerSubPix(m, c, cv::Size(win, win), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 40, 0.001));
  REQUIRE(ours.corners_px.size() == c.size());
  double worst = 0;
  for (const auto& p : ours.corners_px) {
    double nearest = 1e9;
    for (const auto& q : c) nearest = std::min(nearest, std::hypot(p.x() - q.x, p.y() - q.y));
    worst = std::max(worst, nearest);
  }
  CHECK(worst == 0.0);
  // The default (unbiased) moves them, by hundredths of a pixel.
  const BoardCorners unbiased = detect_checkerboard_corners(img, b);
  double moved = 0;
  for (size_t k = 0; k < ours.corners_px.size(); ++k)
    moved = std::max(moved, (unbiased.corners_px[k] - ours.corners_px[k]).norm());
  CHECK(moved > 0.001);
  CHECK(moved < 0.1);
}
