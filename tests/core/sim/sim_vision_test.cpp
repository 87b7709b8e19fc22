// The simulation and the vision pipeline agree on conventions: a rendered, recorded frame read
// back from its sequence is detected with every dot in the order the truth says, centres close to
// the true projected centres, and a pose consistent with the true pose and the reported covariance.
#include <unistd.h>
#include <visp3/io/vpImageIo.h>

#include <catch2/catch.hpp>
#include <filesystem>

#include "core/io/sequence.hpp"
#include "core/sim/experiments.hpp"
#include "core/sim/render.hpp"
#include "core/vision/checkerboard_detect.hpp"
#include "core/vision/dot_detector.hpp"

namespace fs = std::filesystem;

TEST_CASE("recorded T2, R29 and V7 frames are detected as the truth says", "[sim][vision]") {
  const omni::sim::Rig rig = omni::sim::load_default_rig();
  for (const std::string experiment : {"T2", "R29", "V7"}) {
    const std::string dir =
        (fs::temp_directory_path() / ("omni_simvis_" + experiment + std::to_string(::getpid())))
            .string();
    fs::remove_all(dir);
    omni::sim::RunOptions o;
    o.plan.experiment = experiment;
    o.plan.seed = 9;
    o.out_dir = dir;
    o.max_frames = 3;
    omni::sim::run_experiment(rig, o);
    const omni::io::Sequence seq = omni::io::read_sequence(dir);
    REQUIRE(seq.frames.size() == 3);
    for (const omni::io::SequenceFrame& f : seq.frames) {
      INFO(experiment << " frame " << f.index);
      vpImage<unsigned char> img;
      vpImageIo::read(img, seq.path_of(f.image));
      const omni::vision::TargetObservation obs =
          omni::vision::detect_dot_target(img, rig.main.intrinsics, rig.target);
      CHECK(obs.dots_used == rig.target.num_dots());
      const omni::Rigid3d& truth = f.truth->objects.at(0).cam_from_object;
      const auto centres = omni::sim::true_dot_centres(rig.main.intrinsics, truth, rig.target);
      double sum2 = 0;
      for (size_t k = 0; k < obs.dot_index.size(); ++k) {
        const vpImagePoint& c = centres.at(static_cast<size_t>(obs.dot_index[k]));
        sum2 += (obs.centres_px[k] - Eigen::Vector2d(c.get_u(), c.get_v())).squaredNorm();
      }
      const double rms_px = std::sqrt(sum2 / std::max<size_t>(1, obs.dot_index.size()));
      // A wrong order or frame convention would be off by a pitch (tens of pixels); a half-pixel
      // convention slip by 0.5 px. The bound is the vision goal (0.02 px at 2 grey levels of
      // noise, issue 3) with 50 % margin for 3-frame statistics.
      CHECK(rms_px < 0.03);
      // Translation error within 5σ of the reported pose covariance on each axis.
      const Eigen::Vector3d dt = obs.cam_from_target.translation() - truth.translation();
      for (int i = 0; i < 3; ++i) {
        CHECK(std::abs(dt[i]) < 5 * std::sqrt(obs.pose_covariance(i, i)) + 1e-6);
      }
    }
    fs::remove_all(dir);
  }
}

TEST_CASE("recorded calib-outside frames: the board is found where the truth puts it",
          "[sim][vision]") {
  const omni::sim::Rig rig = omni::sim::load_default_rig();
  const std::string dir =
      (fs::temp_directory_path() / ("omni_simvis_outside" + std::to_string(::getpid()))).string();
  fs::remove_all(dir);
  omni::sim::RunOptions o;
  o.plan.experiment = "calib-outside";
  o.plan.seed = 9;
  o.plan.step_deg = 45;  // 8 pan and 8 tilt positions: every aux camera, obliquities up to 55°
  o.out_dir = dir;
  omni::sim::run_experiment(rig, o);
  const omni::io::Sequence seq = omni::io::read_sequence(dir);
  int boards = 0;
  for (const omni::io::SequenceFrame& f : seq.frames) {
    if (f.tag == "link") continue;
    INFO("frame " << f.index << " " << f.camera << " " << f.tag);
    const omni::sim::SimCamera& cam = rig.camera(f.camera);
    vpImage<unsigned char> img;
    vpImageIo::read(img, seq.path_of(f.image));
    const omni::vision::BoardObservation obs =
        omni::vision::detect_checkerboard(img, cam.intrinsics, rig.board);
    const omni::Rigid3d& truth = f.truth->objects.at(0).cam_from_object;
    const auto corners = rig.board.corners_in_board();
    REQUIRE(obs.corners_px.size() == corners.size());
    double sum2 = 0;
    for (size_t k = 0; k < corners.size(); ++k) {
      const vpImagePoint c = omni::sim::project_point(cam.intrinsics, truth * corners[k]);
      sum2 += (obs.corners_px[k] - Eigen::Vector2d(c.get_u(), c.get_v())).squaredNorm();
    }
    const double rms_px = std::sqrt(sum2 / corners.size());
    INFO("corner rms " << rms_px << " px");
    CHECK(rms_px < 0.1);  // a wrong order or 180° turn would be off by squares (≈ 100 px)
    ++boards;
  }
  CHECK(boards >= 16);
  fs::remove_all(dir);
}
