// Checkerboard corners and board pose on rendered aux-camera images (reference rig camera model,
// board at ≈ 1 m), against the true projected corners and the true pose.
#include <catch2/catch.hpp>

#include <cmath>
#include <ctime>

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
