// An image point as a servo feature: pinhole projection and its interaction matrix.
//
// Camera frame C: x right, y down, z along the optical axis. A point p_in_cam = (X, Y, Z), Z > 0,
// has normalised coordinates (x, y) = (X/Z, Y/Z) and pixel u = u0 + fx·x, v = v0 + fy·y.
// Lens distortion is left out of the control law: it changes the gain by a fraction of a percent
// near the image centre, and the loop closes on the measured pixel anyway.
//
// For a point fixed in R seen by a camera moving with body twist ξ_C = (v, ω) (camera frame), the
// image velocity is ṡ = L_px · ξ_C with the classic interaction matrix (Chaumette & Hutchinson
// 2006, eq. 11) scaled to pixels. For a point moving with velocity ṗ_in_cam (in C, relative to a
// still camera), ṡ = P_px · ṗ_in_cam where P_px = ∂s/∂p_in_cam; note L_px's first three columns
// are −P_px.
#pragma once

#include <Eigen/Core>

namespace omni::servo {

/// Pinhole intrinsics [px]. Check() throws InvalidArgument on non-positive or non-finite values.
struct PixelIntrinsics {
  double fx = 1.0, fy = 1.0, u0 = 0.0, v0 = 0.0;
  void Check() const;
};

/// Pixel of p_in_cam [m]; throws NotVisibleError if Z ≤ 0.
Eigen::Vector2d project(const PixelIntrinsics& k, const Eigen::Vector3d& p_in_cam);

/// Interaction matrix of the pixel of p_in_cam (2×6, columns v then ω) [px per m, px per rad].
/// Throws InvalidArgument if Z ≤ 0 or not finite.
Eigen::Matrix<double, 2, 6> interaction_matrix_px(const PixelIntrinsics& k,
                                                  const Eigen::Vector3d& p_in_cam);

/// ∂pixel/∂p_in_cam (2×3) [px per m].
Eigen::Matrix<double, 2, 3> projection_jacobian_px(const PixelIntrinsics& k,
                                                   const Eigen::Vector3d& p_in_cam);

}  // namespace omni::servo
