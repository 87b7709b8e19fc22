// The project's one checkerboard detector: corners (OpenCV) and board pose (pose.hpp), fast enough
// for ~1000 aux-camera images per calibration. docs/vision.md ("Checkerboard").
//
// Cold: cv::findChessboardCorners on a block-downsampled copy (≤ ~1000 px wide), then
// cv::cornerSubPix at full resolution, then (CornerRefinement::kUnbiased, the default) the same
// gradient condition solved on the pixel grid of a smoothed patch: cornerSubPix's corners are
// pulled towards pixel edges by up to 0.04 px on sharp images (docs/vision.md "Checkerboard"). Fast
// path (previous corners known): cornerSubPix straight from the previous corners, accepted if every
// corner stayed within a third of a square and the corners fit a homography of the board to
// `max_homography_rms_px`; otherwise the cold path runs. Order: row-major over inner corners (index
// i·inner_cols + j for corner (i, j) of checkerboard.hpp); OpenCV's 180° ambiguity is resolved by
// the colour of the square outside corner 0 (black by the board's definition), which needs
// inner_cols + inner_rows odd. Frames: cam_from_board maps board-frame points B [m] to the camera
// frame; covariance order as in observation.hpp.
#pragma once

#include <visp3/core/vpImage.h>

#include <Eigen/Core>
#include <vector>

#include "core/camera/intrinsics.hpp"
#include "core/geometry/rigid.hpp"
#include "core/vision/checkerboard.hpp"
#include "core/vision/observation.hpp"

namespace omni::vision {

/// How the corners are refined at full resolution (docs/vision.md "Checkerboard").
enum class CornerRefinement {
  /// cv::cornerSubPix alone (window 0.3 square, ≤ 11 px): OpenCV's corners, as `calibrate
  /// intrinsics` gives them; biased towards pixel edges by up to 0.04 px on sharp images.
  kOpenCV,
  /// cv::cornerSubPix, then its gradient condition solved again on the pixel grid (no
  /// interpolation) of the image smoothed by a Gaussian of σ = min(1.5 px, 0.1 square):
  /// unbiased to ~0.0015 px at blur 0.5–1.2 px; ~1 ms more per 50 corners.
  kUnbiased,
};

struct CheckerboardOptions {
  CornerRefinement refinement = CornerRefinement::kUnbiased;
  int max_search_width_px = 1000;      ///< the cold search image is at most this wide
  double max_homography_rms_px = 0.5;  ///< fast-path acceptance
  bool refine_pose = true;             ///< Gauss–Newton on the camera model after IPPE
  /// Throws InvalidArgument naming the bad field.
  void check() const;
};

/// The corners alone, for callers that need no pose (calibration data).
struct BoardCorners {
  std::vector<Eigen::Vector2d> corners_px;  ///< row-major inner corners [px]
  bool fast_path = false;                   ///< true if found from the previous corners
};

struct BoardObservation {
  std::vector<Eigen::Vector2d> corners_px;  ///< row-major inner corners [px]
  Rigid3d cam_from_board = Rigid3d::Identity();
  Matrix6d pose_covariance = Matrix6d::Zero();
  double reprojection_rms_px = 0;
  bool fast_path = false;  ///< true if found from the previous corners
};

/// Finds the corners of `board`. `previous`: last frame's corners (fast path), or null.
/// Throws as detect_checkerboard.
BoardCorners detect_checkerboard_corners(const vpImage<unsigned char>& image,
                                         const Checkerboard& board,
                                         const CheckerboardOptions& options = {},
                                         const std::vector<Eigen::Vector2d>* previous = nullptr);

/// Finds the corners and the board pose. `previous`: last frame's corners (fast path), or null.
/// A mirrored view cannot be refused: the pattern is symmetric under one reflection, so a mirror
/// image is a front view of the board in another pose (use a dot target where that matters).
/// Throws NotVisibleError if the board is not found, InvalidArgument for an
/// empty image or a board whose inner_cols + inner_rows is even (its 180° turn is ambiguous).
BoardObservation detect_checkerboard(const vpImage<unsigned char>& image,
                                     const camera::Intrinsicsd& cam, const Checkerboard& board,
                                     const CheckerboardOptions& options = {},
                                     const std::vector<Eigen::Vector2d>* previous = nullptr);

}  // namespace omni::vision
