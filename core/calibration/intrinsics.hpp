// Intrinsics by Zhang's method (cv::calibrateCamera), fitted in ViSP's model (projection.hpp):
// OpenCV's k1-only model is the same forward map as ViSP's kud, so OpenCV's solution is refined
// with Ceres on project_point over every image, and kdu (ViSP's inverse term) is fitted to kud
// over the image. docs/calibration.md "Intrinsics".
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/calibration/projection.hpp"
#include "core/geometry/rigid.hpp"

namespace omni {

/// One image of a planar board: points in the board frame (z = 0) [m] and their pixels.
struct IntrinsicsView {
  std::string name;  ///< for messages and the per-image report (e.g. the image file)
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector2d> pixels;
};

struct IntrinsicsResult {
  PinholeKud camera;
  unsigned width = 0, height = 0;
  double rms_px = 0;                     ///< per image coordinate, all images
  std::vector<double> per_image_rms_px;  ///< per image, in input order
  std::vector<Rigid3d> cam_from_board;   ///< per image
  /// Covariance of (px, py, u0, v0, kud) from σ̂²·(JᵀJ)⁻¹ with σ̂ from the residuals.
  Eigen::Matrix<double, 5, 5> covariance = Eigen::Matrix<double, 5, 5>::Zero();
};

/// Calibrates one camera of image size width×height. Throws CalibrationError with the reason for
/// fewer than 3 images, an image with fewer than 6 points, or a failed fit; InvalidArgument for
/// malformed input (points and pixels differ in number, non-planar board points).
IntrinsicsResult calibrate_intrinsics(const std::vector<IntrinsicsView>& views, unsigned width,
                                      unsigned height);

}  // namespace omni
