// Dot-target detection, ordering and pose on rendered images, judged against the renderer's
// ground truth (true projected dot centres, true poses), never against the estimator itself.
#include <catch2/catch.hpp>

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

Result run(const vpCameraParameters& cam, unsigned w, unsigned h, const DotTarget& t,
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
