// `omnimeter calibrate axes --sequence DIR --method paper|bundle|bundle_inside --out FILE`,
// `omnimeter calibrate axes --sequence OUTSIDE --sequence INSIDE --method bundle_joint ...` and
// `omnimeter calibrate intrinsics --sequence DIR --camera NAME --out FILE.xml`: thin calls into
// core/calibration (docs/calibration.md). Progress goes to stderr when it is a terminal; a summary
// goes to stdout.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "core/calibration/calibration_file.hpp"
#include "core/calibration/checkerboard_detect.hpp"
#include "core/calibration/intrinsics.hpp"
#include "core/calibration/sequence_calibration.hpp"
#include "core/calibration/visp_camera.hpp"
#include "core/common/error.hpp"
#include "core/io/sequence.hpp"
#include "core/sim/rig.hpp"
#include "core/vision/camera_model.hpp"
#include "core/vision/image_file.hpp"
#include "plugin/cli/command.hpp"

namespace {

struct CalibrateArgs {
  std::string sequence, out, method = "bundle", rig, camera = "main";
  std::vector<std::string> sequences;  ///< axes: one, or two for bundle_joint (outside, inside)
  double pixel_sigma_px = 0;
  double repeatability_deg = -1;
  double max_axis_sigma_mm = 50.0;
};

std::function<void(size_t, size_t)> progress_bar(const char* what) {
  if (!::isatty(STDERR_FILENO)) return {};
  return [what](size_t done, size_t total) {
    const int width = 40;
    const int filled = total ? static_cast<int>(width * done / total) : width;
    std::fprintf(stderr, "\r  %s [%-*s] %zu/%zu", what, width, std::string(filled, '#').c_str(),
                 done, total);
    if (done == total) std::fprintf(stderr, "\n");
    std::fflush(stderr);
  };
}

omni::Checkerboard board_of(const std::string& rig_path) {
  const omni::sim::Rig rig =
      rig_path.empty() ? omni::sim::load_default_rig() : omni::sim::load_rig(rig_path);
  return rig.board;
}

int run_axes(const CalibrateArgs& a) {
  omni::SequenceCalibrationOptions opt;
  opt.board = board_of(a.rig);
  opt.bundle.pixel_sigma_px = a.pixel_sigma_px;
  if (a.repeatability_deg >= 0) {
    opt.bundle.pan_repeatability_rad = a.repeatability_deg * M_PI / 180.0;
    opt.bundle.tilt_repeatability_rad = a.repeatability_deg * M_PI / 180.0;
  }
  opt.bundle.max_point_sigma_m = a.max_axis_sigma_mm * 1e-3;
  opt.progress = progress_bar("detecting");
  omni::SequenceCalibrationReport report;
  const omni::AxisMethod method = omni::axis_method_from_name(a.method);
  const omni::Calibration cal = omni::calibrate_from_sequences(a.sequences, method, opt, &report);
  omni::write_calibration(a.out, cal);
  const auto& m = cal.model;
  std::printf("calibrate axes: method %s, %zu frames used, %zu skipped, rms %.4f px -> %s\n",
              omni::axis_method_name(method), report.frames_used, report.skipped.size(),
              cal.residuals.rms_px, a.out.c_str());
  std::printf("  residuals: %d points, rms %.4f px, max %.3f px", cal.residuals.observations,
              cal.residuals.rms_px, cal.residuals.max_px);
  if (cal.residuals.pixel_sigma_px > 0) {
    std::printf(", %d outliers, sigma %.4f px", cal.residuals.outliers,
                cal.residuals.pixel_sigma_px);
  }
  std::printf("\n");
  for (int k = 0; k < 2; ++k) {
    const omni::AxisLine& l = k == 0 ? m.axis1 : m.axis2;
    std::printf("  axis %d: direction (%.6f, %.6f, %.6f), point (%.3f, %.3f, %.3f) mm", k + 1,
                l.direction.x(), l.direction.y(), l.direction.z(), l.point.x() * 1e3,
                l.point.y() * 1e3, l.point.z() * 1e3);
    if (cal.estimated[4 * k + 2]) {
      std::printf(", sigma %.4f mm", std::max(cal.sigma(4 * k + 2), cal.sigma(4 * k + 3)) * 1e3);
    }
    std::printf("\n");
  }
  if (cal.valid_range.known) {
    const auto& v = cal.valid_range;
    std::printf("  calibrated range: pan [%.2f, %.2f] deg, tilt [%.2f, %.2f] deg\n",
                v.pan_min_rad * 180 / M_PI, v.pan_max_rad * 180 / M_PI, v.tilt_min_rad * 180 / M_PI,
                v.tilt_max_rad * 180 / M_PI);
  }
  for (const std::string& s : report.skipped) std::fprintf(stderr, "  skipped %s\n", s.c_str());
  return 0;
}

int run_intrinsics(const CalibrateArgs& a) {
  const omni::Checkerboard board = board_of(a.rig);
  const omni::io::Sequence seq = omni::io::read_sequence(a.sequence);
  const auto it = seq.info.cameras.find(a.camera);
  if (it == seq.info.cameras.end()) {
    throw omni::InvalidArgument("the sequence has no camera '" + a.camera + "'");
  }
  const omni::vision::CameraModel cam = omni::vision::load_camera_xml(seq.path_of(it->second));
  std::vector<omni::IntrinsicsView> views;
  const auto progress = progress_bar("detecting");
  size_t done = 0, total = 0;
  for (const auto& f : seq.frames) total += f.camera == a.camera;
  for (const auto& f : seq.frames) {
    if (f.camera != a.camera) continue;
    ++done;
    try {
      const auto img = omni::vision::read_grey_image(seq.path_of(f.image));
      omni::IntrinsicsView v;
      v.name = f.image;
      v.points = board.corners_in_board();
      v.pixels = omni::detect_checkerboard(img.bitmap, img.getWidth(), img.getHeight(), board);
      views.push_back(std::move(v));
    } catch (const omni::NotVisibleError&) {
    }
    if (progress) progress(done, total);
  }
  const omni::IntrinsicsResult r = omni::calibrate_intrinsics(views, cam.width, cam.height);
  omni::write_visp_xml(a.out, a.camera, r.camera, cam.width, cam.height);
  std::printf("calibrate intrinsics: camera %s, %zu images, rms %.4f px -> %s\n", a.camera.c_str(),
              views.size(), r.rms_px, a.out.c_str());
  std::printf("  px %.3f py %.3f u0 %.3f v0 %.3f kud %.6f kdu %.6f\n", r.camera.px, r.camera.py,
              r.camera.u0, r.camera.v0, r.camera.kud, r.camera.kdu);
  for (size_t i = 0; i < views.size(); ++i) {
    std::printf("  %s: rms %.4f px\n", views[i].name.c_str(), r.per_image_rms_px[i]);
  }
  return 0;
}

omni::cli::Registrar reg{
    "calibrate", "Calibrate the stage axes or a camera's intrinsics from a recorded sequence",
    [](CLI::App& app) -> omni::cli::RunFn {
      auto args = std::make_shared<CalibrateArgs>();
      app.require_subcommand(1);
      CLI::App* axes =
          app.add_subcommand("axes", "Axis lines and encoder model -> calibration file");
      axes->add_option("--sequence", args->sequences,
                       "Calibration sequence folder; bundle_joint: give it twice, the outside-in "
                       "sequence first, then the inside-out one")
          ->required();
      axes->add_option("--method", args->method,
                       "paper (the seed's), bundle (= bundle_outside), bundle_inside or "
                       "bundle_joint (outside-in and inside-out sequences in one adjustment)")
          ->check(CLI::IsMember(
              {"paper", "bundle", "bundle_outside", "bundle_inside", "bundle_joint"}));
      axes->add_option("--out", args->out, "Calibration file to write (JSON)")->required();
      axes->add_option("--rig", args->rig, "Rig file giving the board (default: paper-2024)");
      axes->add_option("--pixel-sigma", args->pixel_sigma_px,
                       "Pixel noise sigma [px] (default: estimated from the residuals)");
      axes->add_option("--repeatability-deg", args->repeatability_deg,
                       "Encoder repeatability sigma [deg] (default 0.001)");
      axes->add_option("--max-axis-sigma-mm", args->max_axis_sigma_mm,
                       "Refuse the data if an axis position's sigma exceeds this (default 50)");
      CLI::App* intr = app.add_subcommand("intrinsics", "Camera intrinsics (Zhang) -> ViSP XML");
      intr->add_option("--sequence", args->sequence, "Sequence with board images")->required();
      intr->add_option("--camera", args->camera, "Camera name in the sequence (default main)");
      intr->add_option("--out", args->out, "ViSP XML file to write")->required();
      intr->add_option("--rig", args->rig, "Rig file giving the board (default: paper-2024)");
      return [args, axes] { return axes->parsed() ? run_axes(*args) : run_intrinsics(*args); };
    }};

}  // namespace
