// Intrinsics from image files, every frame accounted for (see intrinsics_images.hpp).
#include "core/calibration/intrinsics_images.hpp"

#include <algorithm>
#include <filesystem>
#include <map>

#include "core/common/error.hpp"
#include "core/io/atomic_file.hpp"
#include "core/vision/checkerboard_detect.hpp"
#include "core/vision/circle_grid.hpp"
#include "core/vision/dot_detector.hpp"
#include "core/vision/image_file.hpp"

namespace omni {
namespace {

std::string size_text(unsigned w, unsigned h) {
  return std::to_string(w) + "x" + std::to_string(h) + " px";
}

// The dot target's dots the detector found, in W, with their centroids. The cue dots are left
// out: they are larger, and a view's circle centres share one radius for the bias correction.
// Fewer than 6 normal dots (calibrate_intrinsics' minimum) is "no board".
void dot_target_view(const vpImage<unsigned char>& img, const DotTarget& target,
                     IntrinsicsView* v) {
  const vision::LocatedDots dots = vision::locate_dots(img, target);
  v->points.clear();
  for (size_t k = 0; k < dots.dot_index.size(); ++k) {
    const int r = dots.dot_index[k] / target.cols, c = dots.dot_index[k] % target.cols;
    if (target.is_cue(r, c)) continue;
    v->points.push_back(target.dot_in_target(r, c));
    v->pixels.push_back(dots.centroids_px[k]);
  }
  if (v->points.size() < 6) {
    throw NotVisibleError("only " + std::to_string(v->points.size()) +
                          " dots of the target besides the cue found, at least 6 are needed");
  }
  v->circle_radius_m = 0.5 * target.dot_diameter_m;
}

}  // namespace

size_t ImageIntrinsics::used() const {
  return static_cast<size_t>(
      std::count_if(frames.begin(), frames.end(), [](const FrameOutcome& f) { return f.used; }));
}

std::vector<std::string> list_image_folder(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InvalidArgument("--images " + dir + ": not a folder");
  std::vector<std::string> out;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.empty() || name[0] == '.') continue;
    std::error_code e2;
    // A dangling link is listed (and reported missing); folders are not frames.
    if (fs::is_directory(it->path(), e2)) continue;
    out.push_back(it->path().string());
  }
  if (ec) throw InvalidArgument("--images " + dir + ": cannot list the folder: " + ec.message());
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<std::string> skipped_frames(const std::vector<FrameOutcome>& frames) {
  std::vector<std::string> out;
  for (const FrameOutcome& f : frames)
    if (!f.used) out.push_back(f.file + ": " + f.reason);
  return out;
}

ImageIntrinsics calibrate_intrinsics_from_images(const std::vector<std::string>& files,
                                                 const vision::CalibrationBoard& board,
                                                 const ImageIntrinsicsOptions& options) {
  namespace fs = std::filesystem;
  ImageIntrinsics out;
  out.frames.resize(files.size());
  // 1. Headers: missing files and non-images, and the sizes.
  std::vector<vision::ImageHeader> headers(files.size());
  std::vector<std::pair<std::pair<unsigned, unsigned>, size_t>> sizes;  // size, count (in order)
  for (size_t i = 0; i < files.size(); ++i) {
    FrameOutcome& f = out.frames[i];
    f.file = files[i];
    std::error_code ec;
    if (!fs::exists(files[i], ec)) {
      f.reason = "missing: no such file";
      continue;
    }
    try {
      headers[i] = vision::read_image_header(files[i], io::read_file(files[i]));
    } catch (const FormatError& e) {
      f.reason = std::string("not an image: ") + e.what();
      continue;
    }
    f.used = true;  // provisionally
    const auto key = std::make_pair(headers[i].width, headers[i].height);
    auto it =
        std::find_if(sizes.begin(), sizes.end(), [&](const auto& s) { return s.first == key; });
    if (it == sizes.end()) {
      sizes.push_back({key, 1});
    } else {
      ++it->second;
    }
  }
  if (options.width > 0 && options.height > 0) {
    out.width = options.width;
    out.height = options.height;
  } else if (!sizes.empty()) {
    // The most common size; the first seen among equals (stable max).
    const auto best =
        std::max_element(sizes.begin(), sizes.end(),
                         [](const auto& a, const auto& b) { return a.second < b.second; });
    out.width = best->first.first;
    out.height = best->first.second;
  }
  const std::string expected =
      options.width > 0 ? "the " + options.size_source + " says " + size_text(out.width, out.height)
                        : "the other images are " + size_text(out.width, out.height);
  // 2. Pixels and the board.
  const std::vector<Eigen::Vector3d> points = board.points_in_board();
  std::vector<IntrinsicsView> views;
  std::vector<size_t> view_frame;
  for (size_t i = 0; i < files.size(); ++i) {
    struct Progress {  // reported for every file, skipped or not, once its search is over
      const ImageIntrinsicsOptions& o;
      size_t done, total;
      ~Progress() {
        if (o.progress) o.progress(done, total);
      }
    } progress{options, i + 1, files.size()};
    FrameOutcome& f = out.frames[i];
    if (!f.used) continue;
    f.used = false;
    if (headers[i].width != out.width || headers[i].height != out.height) {
      f.reason = "other size: " + size_text(headers[i].width, headers[i].height) + ", " + expected;
      continue;
    }
    vpImage<unsigned char> img;
    try {
      img = vision::decode_grey_image(files[i], io::read_file(files[i]));
    } catch (const FormatError& e) {
      f.reason = std::string("corrupt: ") + e.what();
      continue;
    }
    IntrinsicsView v;
    v.name = files[i];
    v.points = points;
    try {
      if (board.kind == vision::CalibrationBoard::Kind::kCheckerboard) {
        // OpenCV's corners (cornerSubPix), as `calibrate intrinsics` has always given them: its
        // result stays OpenCV's calibration on the same corners (docs/calibration.md).
        vision::CheckerboardOptions opencv;
        opencv.refinement = vision::CornerRefinement::kOpenCV;
        v.pixels = vision::detect_checkerboard_corners(img, board.checkerboard, opencv).corners_px;
      } else if (board.kind == vision::CalibrationBoard::Kind::kDotTarget) {
        dot_target_view(img, board.target, &v);
      } else {
        vision::CircleGridCentres c = vision::detect_circle_grid(img, board.circles);
        v.pixels = std::move(c.centres_px);
        v.circle_radius_m = 0.5 * board.circles.diameter_m;
        f.edge_sigma_px = c.edge_sigma_px;
        f.edge_blur_px = c.edge_blur_px;
        f.edge_band_px = c.edge_band_px;
        f.centres = c.centre_method();
      }
    } catch (const NotVisibleError& e) {
      f.reason = std::string("no board: ") + e.what();
      continue;
    }
    f.used = true;
    views.push_back(std::move(v));
    view_frame.push_back(i);
  }
  if (views.size() < static_cast<size_t>(std::max(options.min_frames, 3))) {
    std::string msg = "intrinsics: " + std::to_string(views.size()) + " of " +
                      std::to_string(files.size()) + " images usable, at least " +
                      std::to_string(std::max(options.min_frames, 3)) +
                      " are needed (Zhang's method); skipped:";
    for (const std::string& s : skipped_frames(out.frames)) msg += "\n  " + s;
    throw CalibrationError(msg);
  }
  out.result = calibrate_intrinsics(views, out.width, out.height, options.bias);
  for (size_t k = 0; k < views.size(); ++k) {
    out.frames[view_frame[k]].rms_px = out.result.per_image_rms_px[k];
  }
  out.views = std::move(views);
  return out;
}

}  // namespace omni
