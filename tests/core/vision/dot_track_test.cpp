// Frame-to-frame tracking on rendered sequences: tracked frames measure as well as cold ones,
// a jump falls back to detection, a lost target throws and resets.
#include <catch2/catch.hpp>

#include "core/common/error.hpp"
#include "core/sim/render.hpp"
#include "core/vision/dot_tracker.hpp"
#include "tests/core/vision/fixtures.hpp"

using namespace omni;
using namespace omni::vision;

namespace {
double centre_rms(const TargetObservation& obs, const std::vector<vpImagePoint>& truth) {
  double s = 0;
  for (size_t k = 0; k < obs.dot_index.size(); ++k) {
    const auto& tp = truth[obs.dot_index[k]];
    s += (obs.centres_px[k] - Eigen::Vector2d(tp.get_u(), tp.get_v())).squaredNorm();
  }
  return std::sqrt(s / std::max<size_t>(1, obs.dot_index.size()));
}
}  // namespace

TEST_CASE("tracking follows a moving target and falls back on a jump", "[track]") {
  const auto cam = test::paper_camera();
  const DotTarget t;
  for (bool use_vpdot2 : {true, false}) {
    INFO("use_vpdot2 " << use_vpdot2);
    TrackOptions opt;
    opt.use_vpdot2 = use_vpdot2;
    DotTracker tracker(cam, t, opt);
    for (int i = 0; i < 6; ++i) {
      // 2 mm across, 2 mm along the view, 0.3° tilt and 0.6° spin per frame: 5-10 px of motion.
      const Rigid3d pose =
          test::view(t, 1.6 + 0.002 * i, 0.3 + 0.005 * i, 0.2, 0.01 * i, 0.002 * i);
      const auto img =
          sim::render(cam, test::kPaperWidth, test::kPaperHeight, {{pose, t}}, {}, 40 + i);
      const auto obs = tracker.process(img);
      CHECK(obs.tracked == (i > 0));
      CHECK(obs.dots_used == 49);
      CHECK(centre_rms(obs, sim::true_dot_centres(cam, pose, t)) <= 0.02);
    }
    // A jump to another place: tracking cannot follow, detection finds it again.
    const Rigid3d far = test::view(t, 2.5, 0.6, 1.0, 2.5, -0.1, 0.05);
    const auto img = sim::render(cam, test::kPaperWidth, test::kPaperHeight, {{far, t}}, {}, 77);
    const auto obs = tracker.process(img);
    CHECK_FALSE(obs.tracked);
    CHECK(obs.dots_used == 49);
    CHECK(centre_rms(obs, sim::true_dot_centres(cam, far, t)) <= 0.02);
    // The target leaves the view: an error, and the tracker starts over.
    const auto blank = sim::render(cam, test::kPaperWidth, test::kPaperHeight, {}, {}, 78);
    CHECK_THROWS_AS(tracker.process(blank), NotVisibleError);
    CHECK_FALSE(tracker.tracking());
  }
}

TEST_CASE("a card sliding over the target while tracking: covered dots leave, pose stays right",
          "[track][occlusion]") {
  const auto cam = test::paper_camera();
  const DotTarget t;
  DotTracker tracker(cam, t);
  const Rigid3d pose = test::view(t, 1.5, 0.25, 0.5, 0.3);
  sim::ImageFormation f;
  for (int i = 0; i < 4; ++i) {
    // A white card whose edge advances 7 mm per frame over columns 5-6 from the right.
    Rigid3d card = Rigid3d::Identity();
    card.translation() = Eigen::Vector3d(6 * t.pitch_m + 0.035 - 0.007 * i, 3 * t.pitch_m, -0.0005);
    const sim::FlatPatch patch{0.05, 0.12, f.white, false};
    const auto img = sim::render(cam, test::kPaperWidth, test::kPaperHeight,
                                 {{pose, t}, {pose * card, patch}}, f, 90 + i);
    const auto obs = tracker.process(img);
    INFO("frame " << i << " dots " << obs.dots_used);
    CHECK(obs.tracked == (i > 0));
    CHECK(centre_rms(obs, sim::true_dot_centres(cam, pose, t)) <= 0.02);
    // Frame 1: the card's edge grazes the rim of a whole column of dots: each loses a sliver of
    // its blurred edge and shifts by a few hundredths of a pixel, all the same way, below the
    // outlier floor: a known limit (docs/vision.md "Limits"), ≈ 65 µm ≈ 6σ here. Bound: 10× the
    // 10 µm rms of clean views at this distance; frames 2-3 (column covered) are back near 1σ.
    const Eigen::Vector3d dt = obs.cam_from_target.translation() - pose.translation();
    const double normalised =
        std::sqrt(dt.dot(obs.pose_covariance.topLeftCorner<3, 3>().inverse() * dt));
    WARN("frame " << i << ": " << obs.dots_used << " dots, translation error " << 1e6 * dt.norm()
                  << " um, " << normalised << " sigma");
    CHECK(dt.norm() < 100e-6);
  }
}
