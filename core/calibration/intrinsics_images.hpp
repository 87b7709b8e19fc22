// Intrinsics from image files: every frame used or skipped with its reason
// (docs/calibration.md "Every frame accounted for").
//
// Each file is read (header first), checked for size, decoded and searched for the board; a file
// that is missing, not an image, corrupt, of another size than the others (or than the camera
// XML), or shows no board is skipped with a reason, and the rest is calibrated
// (calibrate_intrinsics). Circle grids and the dot target (its dots found by the dot-target
// detector, the cue dots left out) are calibrated with the perspective-bias correction.
#pragma once

#include <cstddef>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "core/calibration/intrinsics.hpp"
#include "core/vision/board_file.hpp"

namespace omni {

/// What happened to one image file.
struct FrameOutcome {
  std::string file;
  bool used = false;
  std::string reason;  ///< why it was skipped; empty when used
  double rms_px = -1;  ///< used: its reprojection RMS per point [px]; skipped: −1
  /// Circle grids: the σ of the circles' blurred edges, measured (blur and pixel footprint), and
  /// the blur alone, √(σ² − 1/12) [px] (NaN: not measured, or not a circle grid), the edge band
  /// their centres came from [px] (0: the window's centroid, the blur needing a band wider than
  /// the refinement's margin) and that said in words (CircleGridCentres::centre_method: "edge
  /// sigma 0.67 px (blur 0.60 px): edge band 1.50 px"; empty for other boards).
  double edge_sigma_px = std::numeric_limits<double>::quiet_NaN();
  double edge_blur_px = std::numeric_limits<double>::quiet_NaN();
  double edge_band_px = std::numeric_limits<double>::quiet_NaN();
  std::string centres;
};

struct ImageIntrinsicsOptions {
  /// Expected image size (e.g. from a camera XML given with the images); 0×0: the most common
  /// size among the readable images (ties: the first file's).
  unsigned width = 0, height = 0;
  std::string size_source = "camera XML";  ///< named in the skip reason when width > 0
  int min_frames = 3;                      ///< Zhang's method needs 3 views
  CircleBiasOptions bias;
  /// Called once per file, in order, when its turn is over (used or skipped), with (files done,
  /// files): decoding and the board search are the slow part of a long run (the CLI's progress).
  std::function<void(size_t, size_t)> progress;
};

struct ImageIntrinsics {
  IntrinsicsResult result;
  std::vector<FrameOutcome> frames;  ///< one per file, in input order
  /// The used frames' detections (name = file), in the order of result.per_image_rms_px and
  /// result.cam_from_board: what the residual plot draws (intrinsics_plot.hpp in omni_report).
  std::vector<IntrinsicsView> views;
  unsigned width = 0, height = 0;  ///< the image size calibrated
  size_t used() const;
};

/// The regular files of `dir` whose names do not start with '.', sorted by name (the calibration
/// accounts for each: a non-image is skipped with its reason). InvalidArgument if `dir` is not a
/// readable folder.
std::vector<std::string> list_image_folder(const std::string& dir);

/// Calibrates from `files` showing `board`. Throws CalibrationError when fewer than
/// options.min_frames frames remain, its message listing every skipped file and why (and what
/// calibrate_intrinsics throws on the rest).
ImageIntrinsics calibrate_intrinsics_from_images(const std::vector<std::string>& files,
                                                 const vision::CalibrationBoard& board,
                                                 const ImageIntrinsicsOptions& options = {});

/// "file: reason" lines of the skipped frames.
std::vector<std::string> skipped_frames(const std::vector<FrameOutcome>& frames);

}  // namespace omni
