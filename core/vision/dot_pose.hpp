// Target pose from dot centres: initial pose by IPPE (OpenCV, planar PnP) on undistorted points,
// then Gauss–Newton (Levenberg–Marquardt damped) on the pixel reprojection error through ViSP's
// forward model (kud), iterated with the perspective-bias correction of the circle centres
// (MATH.md "Target pose"), with outlier rejection and the covariance Σ = σ²·(JᵀJ)⁻¹.
// Frames, units and the covariance's parameter order: observation.hpp.
#pragma once

#include <visp3/core/vpCameraParameters.h>

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "core/geometry/rigid.hpp"
#include "core/vision/observation.hpp"
#include "core/vision/target.hpp"

namespace omni::vision {

struct PoseOptions {
  enum class Method {
    kAllDots,    ///< every visible dot (the project's method)
    kCornerP4P,  ///< only the four corner dots (the seed's P4P), refined on those four
  };
  Method method = Method::kAllDots;
  bool bias_correction = true;  ///< correct centroids to centre images (MATH.md)
  int bias_iterations = 3;      ///< pose → correction → pose rounds
  double sigma_px = 0;          ///< per-coordinate centre σ for the covariance; 0: from residuals
  double outlier_min_px = 0.3;  ///< residuals below this are never outliers [px]
  double outlier_sigmas = 5.0;  ///< … nor below this many robust σ
  int min_dots = 6;             ///< fewer inliers than this: NotVisibleError (kAllDots)
  int max_iterations = 30;      ///< Gauss–Newton iterations per solve
  /// Throws InvalidArgument naming the bad field.
  void Check() const;
};

/// Estimates the pose from measured area centroids `centroids_px` of the dots `dot_index`.
/// `initial`: a pose to start from (tracking); otherwise IPPE. Throws NotVisibleError when too few
/// dots remain, InvalidArgument for mismatched inputs.
TargetObservation estimate_dot_pose(const vpCameraParameters& cam, const DotTarget& target,
                                    const std::vector<int>& dot_index,
                                    const std::vector<Eigen::Vector2d>& centroids_px,
                                    const PoseOptions& options = {},
                                    const std::optional<Rigid3d>& initial = std::nullopt);

/// Gauss–Newton refinement of `cam_from_target` on points `p_in_target` ↔ pixels `uv`.
/// Returns the final 2N residuals (predicted − measured) and the 2N×6 Jacobian at the solution.
Rigid3d refine_pose(const vpCameraParameters& cam, const std::vector<Eigen::Vector3d>& p_in_target,
                    const std::vector<Eigen::Vector2d>& uv, Rigid3d cam_from_target,
                    int max_iterations, Eigen::VectorXd* residuals = nullptr,
                    Eigen::MatrixXd* jacobian = nullptr);

/// Planar PnP (IPPE) on undistorted normalised points; the solution with the lower error.
Rigid3d initial_pose(const vpCameraParameters& cam, const std::vector<Eigen::Vector3d>& p_in_target,
                     const std::vector<Eigen::Vector2d>& uv);

}  // namespace omni::vision
