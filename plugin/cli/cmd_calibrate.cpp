// `omnimeter calibrate axes --sequence DIR --method paper|bundle|bundle_inside --out FILE`,
// `omnimeter calibrate axes --sequence OUTSIDE --sequence INSIDE --method bundle_joint ...` and
// `omnimeter calibrate intrinsics --images DIR --board FILE --out FILE.xml` (or --sequence DIR
// --camera NAME): thin calls into
// core/calibration (docs/calibration.md). Progress goes to stderr: a bar when it is a terminal;
// intrinsics, when it is not (a log), a line per tenth of the frames. A summary goes to stdout,
// with the estimated noise, the quality figures and their limits. A refused calibration
// (CalibrationError) writes no file and exits 5; with --force it is written marked failed and the
// exit code is still 5.

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/calibration/calibration_file.hpp"
#include "core/calibration/intrinsics.hpp"
#include "core/calibration/intrinsics_images.hpp"
#include "core/calibration/sequence_calibration.hpp"
#include "core/common/error.hpp"
#include "core/io/atomic_file.hpp"
#include "core/io/json_file.hpp"
#include "core/io/sequence.hpp"
#include "core/sim/rig.hpp"
#include "core/vision/board_file.hpp"
#include "core/vision/visp_camera.hpp"
#include "plugin/cli/command.hpp"
#include "plugin/cli/progress.hpp"
#include "plugin/report/intrinsics_plot.hpp"

namespace {

struct CalibrateArgs {
  std::string sequence, out, method = "bundle", rig, camera = "main";
  std::string images, board, camera_xml;  ///< intrinsics from a plain folder
  std::string plot;                       ///< intrinsics: the residual plot (SVG) to write
  std::vector<std::string> sequences;     ///< axes: one, or two for bundle_joint (outside, inside)
  double pixel_sigma_px = 0;
  double repeatability_deg = -1;
  double harmonic_bound_deg = omni::BundleOptions{}.harmonic_bound_rad * 180.0 / M_PI;
  omni::QualityLimits limits;
  bool force = false;
};

// --plot's folder must exist before a long run, not only at its end.
void check_plot_path(const std::string& path) {
  namespace fs = std::filesystem;
  const fs::path p(path);
  const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  std::error_code ec;
  if (p.filename().empty() || fs::is_directory(p, ec)) {
    throw omni::InvalidArgument("--plot " + path + ": not a file name");
  }
  if (!fs::is_directory(dir, ec)) {
    throw omni::InvalidArgument("--plot " + path + ": no folder " + dir.string());
  }
}

// The board: from --rig when given (printed: it overrides the sequence's), else the one the
// sequence's own rig copy describes (omni::sequence_board; an error naming the file if none).
omni::Checkerboard board_of(const std::string& rig_path, const std::string& sequence) {
  if (rig_path.empty()) return omni::sequence_board(sequence);
  std::printf("calibrate: board from --rig %s (not the sequence's)\n", rig_path.c_str());
  return omni::sim::load_rig(rig_path).board;
}

// calibrate axes: the checkerboard of a board file (--board, printed: it overrides the sequence's)
// or board_of. The outside-in detection finds checkerboards only, so another type is refused
// naming the file and its type.
omni::Checkerboard axes_board(const CalibrateArgs& a) {
  if (a.board.empty()) return board_of(a.rig, a.sequences.front());
  if (!a.rig.empty())
    throw omni::InvalidArgument("calibrate axes: give --board or --rig, not both");
  const omni::vision::CalibrationBoard b = omni::vision::load_board(a.board);
  if (b.kind != omni::vision::CalibrationBoard::Kind::kCheckerboard) {
    throw omni::InvalidArgument("--board " + a.board + ": a board of type \"" + b.type_name() +
                                "\" (" + b.describe() +
                                "); calibrate axes needs a checkerboard (the outside-in views "
                                "find checkerboards only)");
  }
  std::printf("calibrate: board from --board %s (%s, not the sequence's)\n", a.board.c_str(),
              b.describe().c_str());
  return b.checkerboard;
}

void print_noise(const omni::Calibration& cal) {
  const omni::NoiseEstimates& n = cal.noise;
  if (n.pixel.empty()) return;
  std::printf("  noise (%d rounds):", n.rounds);
  for (const omni::VarianceEstimate& e : n.pixel) {
    if (e.estimated) {
      std::printf(" %s %.4g +- %.2g px;", e.name.c_str(), e.sigma, e.sigma_of_sigma);
    } else {
      std::printf(" %s %.4g px (%s);", e.name.c_str(), e.sigma, e.note.c_str());
    }
  }
  std::printf("\n");
  for (const omni::VarianceEstimate* e : {&n.pan, &n.tilt}) {
    constexpr double d = 180.0 / M_PI;
    if (e->estimated) {
      std::printf("  %s repeatability %.4g +- %.2g deg (estimated, redundancy %.0f)\n",
                  e->name.c_str(), e->sigma * d, e->sigma_of_sigma * d, e->redundancy);
    } else {
      std::printf("  %s repeatability %.4g deg (%s)\n", e->name.c_str(), e->sigma * d,
                  e->note.c_str());
    }
  }
}

void print_quality(const omni::Calibration& cal) {
  const omni::CalibrationQuality& q = cal.quality;
  if (q.status == omni::CalibrationQuality::Status::kNotChecked) {
    std::printf("  quality: not checked (the %s method has no covariance)\n",
                cal.provenance.method.c_str());
    return;
  }
  const omni::QualityLimits& l = q.limits;
  for (const omni::DataSetFit& f : q.data_sets) {
    std::printf(
        "  %s: %d points, rms %.4g px, robust sigma %.4g px / per-view %.4g px = %.2f "
        "(limit %.2f), outliers %d (%.2f %%), inconsistent views %d of %d (limit %.1f %%)\n",
        f.name.c_str(), f.points, f.rms_px, f.robust_sigma_px, f.view_sigma_px,
        f.view_sigma_px > 0 ? f.robust_sigma_px / f.view_sigma_px : 0.0, l.max_residual_ratio,
        f.outliers, f.points ? 100.0 * f.outliers / f.points : 0.0, f.inconsistent_views, f.views,
        100 * l.max_outlier_fraction);
    for (const std::string& n : f.inconsistent_view_names) {
      std::printf("    inconsistent view: %s\n", n.c_str());
    }
  }
  std::printf(
      "  sigma: axis direction %.3g / %.3g deg (limit %.3g), axis position %.3g / %.3g mm "
      "(limit %.3g), encoder %.3g / %.3g deg (limit %.3g)\n",
      q.axis_direction_sigma_deg[0], q.axis_direction_sigma_deg[1], l.max_direction_sigma_deg,
      q.axis_point_sigma_mm[0], q.axis_point_sigma_mm[1], l.max_point_sigma_mm,
      q.encoder_sigma_deg[0], q.encoder_sigma_deg[1], l.max_encoder_sigma_deg);
  std::printf("  normal matrix: sigma inflation %.3g (limit %.3g), weakest direction: %s\n",
              q.sigma_inflation, l.max_sigma_inflation, q.weakest_direction.c_str());
  if (l.check_restart && q.restart_shift_sigma >= 0) {
    std::printf("  restart from 1 sigma away: back within %.2g sigma (limit %.2g)\n",
                q.restart_shift_sigma, l.max_restart_shift_sigma);
  } else if (l.check_restart) {
    std::printf("  restart from 1 sigma away: not tried (refused already)\n");
  }
  std::printf("  quality: %s\n", omni::quality_status_name(q.status));
  for (const std::string& r : q.reasons) std::printf("    refused: %s\n", r.c_str());
}

int run_axes(const CalibrateArgs& a) {
  omni::SequenceCalibrationOptions opt;
  const omni::AxisMethod method = omni::axis_method_from_name(a.method);
  if (method != omni::AxisMethod::kBundleInside) opt.board = axes_board(a);
  opt.bundle.pixel_sigma_px = a.pixel_sigma_px;
  if (a.repeatability_deg >= 0) {
    opt.bundle.pan_repeatability_rad = a.repeatability_deg * M_PI / 180.0;
    opt.bundle.tilt_repeatability_rad = a.repeatability_deg * M_PI / 180.0;
    opt.bundle.estimate_repeatability = false;
    std::printf(
        "calibrate: encoder repeatability %.5f deg on both axes, given by "
        "--repeatability-deg (not estimated)\n",
        a.repeatability_deg);
  }
  opt.bundle.harmonic_bound_rad = a.harmonic_bound_deg * M_PI / 180.0;
  opt.bundle.quality = a.limits;
  opt.bundle.keep_failed = a.force;
  opt.progress = omni::cli::frame_progress("detecting");
  omni::SequenceCalibrationReport report;
  const omni::Calibration cal = omni::calibrate_from_sequences(a.sequences, method, opt, &report);
  omni::write_calibration(a.out, cal);
  const auto& m = cal.model;
  std::printf("calibrate axes: method %s, %zu frames used, %zu skipped, rms %.4f px -> %s%s\n",
              omni::axis_method_name(method), report.frames_used, report.skipped.size(),
              cal.residuals.rms_px, a.out.c_str(),
              cal.quality.failed() ? " (marked failed: --force)" : "");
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
  if (!report.association.empty()) {
    std::printf("  static targets told apart by %s\n", report.association.c_str());
  }
  if (cal.valid_range.known) {
    const auto& v = cal.valid_range;
    std::printf("  calibrated range: pan [%.2f, %.2f] deg, tilt [%.2f, %.2f] deg\n",
                v.pan_min_rad * 180 / M_PI, v.pan_max_rad * 180 / M_PI, v.tilt_min_rad * 180 / M_PI,
                v.tilt_max_rad * 180 / M_PI);
  }
  if (!cal.provenance.notes.empty()) std::printf("  notes: %s\n", cal.provenance.notes.c_str());
  print_noise(cal);
  print_quality(cal);
  for (const std::string& s : report.skipped) std::fprintf(stderr, "  skipped %s\n", s.c_str());
  const std::string refusal = omni::calibration_refusal(cal);
  if (!cal.quality.failed() && !refusal.empty()) {
    std::printf("  not for measuring: %s\n", refusal.c_str());
  }
  if (cal.quality.failed()) {
    std::fprintf(stderr,
                 "omnimeter: calibration refused (written with --force, marked failed: measure, "
                 "serve and the C ABI will not use it)\n");
    return 5;
  }
  return 0;
}

// The side file next to the camera XML: cam.xml -> cam.json.
std::string report_path(const std::string& xml) {
  const size_t dot = xml.rfind('.');
  const size_t slash = xml.rfind('/');
  if (dot != std::string::npos && (slash == std::string::npos || dot > slash)) {
    return xml.substr(0, dot) + ".json";
  }
  return xml + ".json";
}

void write_intrinsics_report(const std::string& path, const CalibrateArgs& a,
                             const omni::vision::CalibrationBoard& board,
                             const omni::ImageIntrinsics& run) {
  const omni::IntrinsicsResult& r = run.result;
  nlohmann::json doc = omni::io::make_document("omnimeter.intrinsics_report", 1);
  doc["camera_xml"] = a.out;
  doc["board"] = omni::vision::board_file_json(board);
  // The board file's "target" is relative to the board file, not to this report.
  if (!board.target_path.empty()) doc["board"]["target_path"] = board.target_path;
  doc["image_width_px"] = run.width;
  doc["image_height_px"] = run.height;
  doc["rms_convention"] = "per point: sqrt(sum |e|^2 / N) over the N points (OpenCV, ViSP)";
  doc["rms_px"] = r.rms_px;
  const char* names[5] = {"px", "py", "u0", "v0", "kud"};
  const double values[5] = {r.camera.px, r.camera.py, r.camera.u0, r.camera.v0, r.camera.kud};
  nlohmann::json params = nlohmann::json::object(), sigma = nlohmann::json::object();
  nlohmann::json cov = nlohmann::json::array();
  for (int i = 0; i < 5; ++i) {
    params[names[i]] = values[i];
    sigma[names[i]] = std::sqrt(r.covariance(i, i));
    nlohmann::json row = nlohmann::json::array();
    for (int j = 0; j < 5; ++j) row.push_back(r.covariance(i, j));
    cov.push_back(row);
  }
  params["kdu"] = r.camera.kdu;
  doc["parameters"] = params;
  doc["without_distortion"] = {{"px", r.without_distortion.px},
                               {"py", r.without_distortion.py},
                               {"u0", r.without_distortion.u0},
                               {"v0", r.without_distortion.v0},
                               {"rms_px", r.without_distortion_rms_px}};
  doc["sigma"] = sigma;
  doc["covariance_order"] = {"px", "py", "u0", "v0", "kud"};
  doc["covariance"] = cov;
  doc["centre_bias_round_change_px"] = r.bias_round_change_px;
  nlohmann::json frames = nlohmann::json::array();
  for (const omni::FrameOutcome& f : run.frames) {
    nlohmann::json j = {{"file", f.file}, {"used", f.used}, {"reason", f.reason}};
    j["rms_px"] = f.used ? nlohmann::json(f.rms_px) : nlohmann::json(nullptr);
    if (board.kind == omni::vision::CalibrationBoard::Kind::kCircleGrid) {
      auto number = [](double x) {
        return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json();
      };
      j["edge_sigma_px"] = number(f.edge_sigma_px);
      j["edge_blur_px"] = number(f.edge_blur_px);
      j["edge_band_px"] = number(f.edge_band_px);
      j["centres"] = f.centres;
    }
    frames.push_back(j);
  }
  doc["frames"] = frames;
  omni::io::write_file_atomic(path, doc.dump(2) + "\n");
}

int run_intrinsics(const CalibrateArgs& a) {
  if (a.images.empty() == a.sequence.empty()) {
    throw omni::InvalidArgument("calibrate intrinsics: give --images DIR or --sequence DIR (one)");
  }
  omni::vision::CalibrationBoard board;
  omni::ImageIntrinsicsOptions opt;
  std::vector<std::string> files;
  std::string camera_name = a.camera;
  if (!a.images.empty()) {
    if (a.board.empty()) throw omni::InvalidArgument("--images needs --board FILE");
    board = omni::vision::load_board(a.board);
    files = omni::list_image_folder(a.images);
    if (!a.camera_xml.empty()) {
      const omni::camera::Camera cam = omni::vision::load_camera_xml(a.camera_xml);
      opt.width = cam.width;
      opt.height = cam.height;
      opt.size_source = "camera XML " + a.camera_xml;
    }
  } else {
    if (!a.board.empty()) {
      board = omni::vision::load_board(a.board);
    } else {
      board.name = "sequence";
      board.checkerboard = board_of(a.rig, a.sequence);
    }
    const omni::io::Sequence seq = omni::io::read_sequence(a.sequence);
    const auto it = seq.info.cameras.find(a.camera);
    if (it == seq.info.cameras.end()) {
      throw omni::InvalidArgument("the sequence has no camera '" + a.camera + "'");
    }
    const omni::camera::Camera cam = omni::vision::load_camera_xml(seq.path_of(it->second));
    opt.width = cam.width;
    opt.height = cam.height;
    opt.size_source = "sequence's camera XML";
    for (const auto& f : seq.frames)
      if (f.camera == a.camera) files.push_back(seq.path_of(f.image));
  }
  if (!a.plot.empty()) check_plot_path(a.plot);
  opt.progress = omni::cli::frame_progress("detecting");
  std::printf("calibrate intrinsics: board %s (%s), %zu files\n", board.name.c_str(),
              board.describe().c_str(), files.size());
  std::fflush(stdout);
  const omni::ImageIntrinsics run = omni::calibrate_intrinsics_from_images(files, board, opt);
  const omni::IntrinsicsResult& r = run.result;
  omni::vision::save_camera_xml(a.out,
                                omni::camera::Camera{camera_name, r.camera, run.width, run.height},
                                &r.without_distortion);
  const std::string report = report_path(a.out);
  write_intrinsics_report(report, a, board, run);
  std::printf(
      "calibrate intrinsics: camera %s, %ux%u px, %zu of %zu images used, rms %.4f px per point "
      "(sqrt(sum |e|^2 / N), the OpenCV/ViSP convention) -> %s, report %s\n",
      camera_name.c_str(), run.width, run.height, run.used(), run.frames.size(), r.rms_px,
      a.out.c_str(), report.c_str());
  auto sd = [&](int i) { return std::sqrt(r.covariance(i, i)); };
  std::printf(
      "  px %.3f +- %.3f  py %.3f +- %.3f  u0 %.3f +- %.3f  v0 %.3f +- %.3f  kud %.6f +- "
      "%.6f  kdu %.6f (sigma: 1 sigma from the covariance)\n",
      r.camera.px, sd(0), r.camera.py, sd(1), r.camera.u0, sd(2), r.camera.v0, sd(3), r.camera.kud,
      sd(4), r.camera.kdu);
  const omni::camera::Intrinsicsd& nd = r.without_distortion;
  std::printf(
      "  without distortion (perspectiveProjWithoutDistortion in the XML): px %.3f py %.3f u0 "
      "%.3f v0 %.3f, rms %.4f px per point\n",
      nd.px, nd.py, nd.u0, nd.v0, r.without_distortion_rms_px);
  if (!r.bias_round_change_px.empty()) {
    std::printf(
        "  circle centres: perspective bias corrected in %zu rounds (largest correction %.4f "
        "px, last change %.2g px)\n",
        r.bias_round_change_px.size(), r.bias_round_change_px.front(),
        r.bias_round_change_px.back());
  }
  std::printf(
      "  kdu round trip (pixel -> metre with kdu -> pixel with kud): %.4f px rms, %.4f px "
      "max over the image; %.4f px rms, %.4f px max at the %d points\n",
      r.kdu_fit.round_trip.rms_px, r.kdu_fit.round_trip.max_px, r.kdu_round_trip_at_corners.rms_px,
      r.kdu_round_trip_at_corners.max_px, r.kdu_round_trip_at_corners.pixels);
  if (std::isfinite(r.kdu_fit.monotonic_radius_px)) {
    std::printf(
        "  the distortion is monotonic out to %.1f px from the principal point (%.1f %% of "
        "the image inside it)\n",
        r.kdu_fit.monotonic_radius_px, 100.0 * r.kdu_fit.image_fraction);
  } else {
    std::printf("  the distortion is monotonic over the whole image (kud >= 0)\n");
  }
  if (!a.plot.empty()) {
    omni::report::write_intrinsics_plot(a.plot, run.views, r);
    std::printf("  plot: residuals x%g per image and the radial distortion curve -> %s\n",
                omni::report::residual_plot_scale(run.views, r), a.plot.c_str());
  }
  for (const omni::FrameOutcome& f : run.frames) {
    if (f.used) {
      std::printf("  %s: used, rms %.4f px per point%s%s\n", f.file.c_str(), f.rms_px,
                  f.centres.empty() ? "" : "; ", f.centres.c_str());
    } else {
      std::printf("  %s: skipped: %s\n", f.file.c_str(), f.reason.c_str());
      std::fprintf(stderr, "  skipped %s: %s\n", f.file.c_str(), f.reason.c_str());
    }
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
      axes->add_option("--rig", args->rig,
                       "Rig file whose board to use instead of the one in the outside-in "
                       "sequence's rig copy (default: the sequence's)");
      axes->add_option("--board", args->board,
                       "Board file (omnimeter.board) of the checkerboard on the stage, instead "
                       "of the sequence's rig copy's (printed when used; other types are "
                       "refused)");
      axes->add_option("--pixel-sigma", args->pixel_sigma_px,
                       "Pixel noise sigma [px] (default: estimated from the residuals)");
      axes->add_option("--repeatability-deg", args->repeatability_deg,
                       "Override the encoder repeatability sigma [deg] on both axes, used as given "
                       "(printed when used; default: estimated per axis from the data)");
      axes->add_option("--harmonic-bound-deg", args->harmonic_bound_deg,
                       "The stage's bound on each encoder harmonic's amplitude [deg] (its "
                       "periodic error, from its specification): the prior of harmonics the "
                       "data cannot see (an axis turning < 90 deg); 0 fixes them at zero")
          ->check(CLI::NonNegativeNumber)
          ->capture_default_str();
      axes->add_option("--max-axis-sigma-mm", args->limits.max_point_sigma_mm,
                       "Refuse the calibration if an axis position's sigma exceeds this")
          ->capture_default_str();
      axes->add_option("--max-outlier-share", args->limits.max_outlier_fraction,
                       "Refuse it if a data set has more outliers (beyond 3 sigma) than this share")
          ->capture_default_str();
      axes->add_option("--max-residual-ratio", args->limits.max_residual_ratio,
                       "Refuse it if a data set's robust reprojection sigma exceeds this multiple "
                       "of the pixel sigma of the same points fitted view by view")
          ->capture_default_str();
      axes->add_flag("--force", args->force,
                     "Write a refused calibration anyway, marked failed inside the file (for "
                     "inspection; measure, serve and the C ABI refuse it); the exit code stays 5");
      CLI::App* intr = app.add_subcommand("intrinsics", "Camera intrinsics (Zhang) -> ViSP XML");
      intr->add_option("--images", args->images,
                       "Folder of board photographs (every file is used or skipped with its "
                       "reason; no manifest, angles or camera XML needed)");
      intr->add_option("--sequence", args->sequence, "Sequence with board images");
      intr->add_option("--board", args->board,
                       "Board file (omnimeter.board: checkerboard, circle grid or dot_target; "
                       "required with --images; with --sequence it replaces the rig's "
                       "checkerboard)");
      intr->add_option("--camera-xml", args->camera_xml,
                       "With --images: a ViSP camera XML whose image size the images must have "
                       "(default: the most common size among them)");
      intr->add_option("--camera", args->camera,
                       "Camera name: in the sequence, and in the XML written (default main)");
      intr->add_option("--out", args->out, "ViSP XML file to write")->required();
      intr->add_option("--plot", args->plot,
                       "SVG file to write: each image's residuals as arrows (scale stated) and "
                       "the radial distortion curve (docs/calibration.md \"The residual plot\")");
      intr->add_option("--rig", args->rig,
                       "Rig file whose board to use instead of the sequence's (default: the "
                       "sequence's rig copy)");
      return [args, axes] { return axes->parsed() ? run_axes(*args) : run_intrinsics(*args); };
    }};

}  // namespace
