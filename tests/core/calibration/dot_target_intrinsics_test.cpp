// Intrinsics from photographs of the instrument's own dot target (board type "dot_target",
// docs/calibration.md "Boards"): the paper-7x7 target rendered at 25–40°, 0.3 m away, through a
// known distorted camera, written as image files and calibrated through the board file in
// share/boards (the dot-target detector, the cue dots left out, the perspective-bias correction).
// The result is held to the true camera within 3σ of its own covariance.
#include <unistd.h>
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "core/calibration/intrinsics_images.hpp"
#include "core/sim/render.hpp"
#include "core/vision/board_file.hpp"

namespace fs = std::filesystem;
using namespace omni;

namespace {

std::string share(const std::string& rel) {
  const char* dir = std::getenv("OMNI_SHARE_DIR");
  return std::string(dir ? dir : "share") + "/" + rel;
}

void write_pgm(const std::string& path, const vpImage<unsigned char>& img) {
  std::ofstream o(path, std::ios::binary);
  o << "P5\n" << img.getWidth() << " " << img.getHeight() << "\n255\n";
  o.write(reinterpret_cast<const char*>(img.bitmap), img.getWidth() * img.getHeight());
}

struct Dir {
  fs::path path = fs::temp_directory_path() / ("omni_dot_intr_" + std::to_string(::getpid()));
  Dir() { fs::create_directories(path); }
  ~Dir() { fs::remove_all(path); }
};

}  // namespace

TEST_CASE("the dot target as a board: intrinsics within 3 sigma of the true camera",
          "[intrinsics][dot_target]") {
  const vision::CalibrationBoard board = vision::load_board(share("boards/paper-7x7-target.json"));
  REQUIRE(board.kind == vision::CalibrationBoard::Kind::kDotTarget);
  REQUIRE(board.target.cue_dots.size() == 4);
  const camera::Intrinsicsd truth{800, 805, 330, 236, -0.08, 0};
  const Eigen::Vector3d centre = board.target.centre_in_target();
  Dir dir;
  std::vector<std::string> files;
  for (int v = 0; v < 10; ++v) {
    // Tilted 25–40° about an axis turning with the view, the target turned in its plane, off
    // the image centre, so that focal length, principal point and kud are all observed.
    const double phi = v * 2 * M_PI / 10;
    const Eigen::Vector3d axis(std::cos(phi), std::sin(phi), 0);
    const double tilt = (25 + 15 * ((v % 3) / 2.0)) * M_PI / 180;
    const Eigen::Matrix3d r =
        Eigen::AngleAxisd(tilt, axis).toRotationMatrix() *
        Eigen::AngleAxisd(0.4 * v, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const Eigen::Vector3d at(0.03 * std::cos(2 * phi), 0.02 * std::sin(3 * phi), 0.3);
    const sim::PlanarObject o{make_rigid<double>(r, at - r * centre), board.target};
    const std::string file = (dir.path / ("view" + std::to_string(v) + ".pgm")).string();
    write_pgm(file, sim::render(truth, 640, 480, {o}, sim::ImageFormation{}, 300 + v));
    files.push_back(file);
  }
  const ImageIntrinsics run = calibrate_intrinsics_from_images(files, board);
  for (const FrameOutcome& f : run.frames) {
    INFO(f.file << ": " << f.reason);
    CHECK(f.used);
  }
  // Every view's points are normal dots (no cue dot: it has another radius), with one radius.
  for (const IntrinsicsView& view : run.views) {
    CHECK(view.circle_radius_m == 0.5 * board.target.dot_diameter_m);
    CHECK(view.points.size() >= 40);
    CHECK(view.points.size() <= 45);
  }
  const IntrinsicsResult& r = run.result;
  REQUIRE_FALSE(r.bias_round_change_px.empty());
  CHECK(r.bias_round_change_px.back() < 1e-4);
  const double t[4] = {truth.px, truth.py, truth.u0, truth.v0};
  const double e[4] = {r.camera.px, r.camera.py, r.camera.u0, r.camera.v0};
  const char* names[4] = {"px", "py", "u0", "v0"};
  for (int i = 0; i < 4; ++i) {
    const double s = std::sqrt(r.covariance(i, i));
    WARN(names[i] << ": truth " << t[i] << ", estimated " << e[i] << ", sigma " << s << " ("
                  << (e[i] - t[i]) / s << " sigma)");
    CHECK(s > 0);
    CHECK(std::abs(e[i] - t[i]) < 3 * s);
  }
  CHECK(r.rms_px < 0.1);
}
