// What one image says about a dot target: which dots were seen where, and the target's pose.
//
// Frames and units: pixels (u = column, v = row; integer at pixel centres); cam_from_target maps
// target-frame points W [m] to the camera frame C (x right, y down, z forward) [m].
// Pose covariance: 6×6 over the parameters δ = (δt_x, δt_y, δt_z, δr_x, δr_y, δr_z), a LEFT
// perturbation in the camera frame: true ≈ (Exp(δr)·R, t + δt), δt [m], δr rotation vector [rad].
// A target point q_W maps to p_C = R·q_W + t with ∂p_C/∂δ = [ I₃ | −[R·q_W]× ].
#pragma once

#include <Eigen/Core>
#include <vector>

#include "core/geometry/rigid.hpp"

namespace omni::vision {

using Matrix6d = Eigen::Matrix<double, 6, 6>;

struct TargetObservation {
  /// Centres used by the pose, after perspective-bias correction: the estimated image of each
  /// dot's centre [px]. Parallel to dot_index.
  std::vector<Eigen::Vector2d> centres_px;
  /// The measured area centroids before bias correction [px], parallel to dot_index.
  std::vector<Eigen::Vector2d> centroids_px;
  std::vector<int> dot_index;       ///< row-major index r·cols + c of each centre
  std::vector<int> rejected_index;  ///< dots found but rejected as outliers (occluded, stray)
  Rigid3d cam_from_target = Rigid3d::Identity();
  Matrix6d pose_covariance = Matrix6d::Zero();  ///< see the file comment for the order
  double reprojection_rms_px = 0;               ///< rms of the final residuals (2-D, per dot)
  double sigma_px = 0;                          ///< the per-coordinate σ used in the covariance
  int dots_used = 0;
  bool tracked = false;  ///< true if this came from tracking, false from a cold detection
};

}  // namespace omni::vision
