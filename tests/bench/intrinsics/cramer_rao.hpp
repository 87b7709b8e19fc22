// The Cramér–Rao bound of circle-grid intrinsics on rendered images (bench_intrinsics; docs/
// calibration.md "The principal point's floor: the Cramér–Rao bound"): each circle centre's Fisher
// information from the renderer, and the bound of (px, py, u0, v0, kud) it gives through the
// projection at the truth.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "core/camera/intrinsics.hpp"
#include "core/geometry/rigid.hpp"
#include "core/sim/render.hpp"
#include "core/vision/target.hpp"

namespace omni::bench {

// The Fisher information (2×2, 1/px²) of each circle's image position in one view, as an unbiased
// estimator at the Cramér–Rao bound would see it: Σ g gᵀ / σ² over the circle's pixels, g the
// rendered image's derivative with respect to the circle's image position and σ² the rendering's
// noise plus the 8-bit rounding (1/12 grey²). g is taken from two renders without noise at
// u0 ± δ (and v0 ± δ): moving the principal point moves every projected point by the same
// pixels, the illumination staying put, which is what moving the circle does. (A central
// difference across neighbouring pixels instead widens the blurred edge by the pixel pair and
// underestimates Σ g² by 25 % at 0.6 px of blur.) A pixel belongs to the circle whose true
// centre image is nearest, within its rim's reach plus 4 px (so that neither a neighbour's edge
// nor the board's enters). Only the position is estimated (the circle's size, contrast and the
// background taken as known): the bound is the lowest any centre estimator can reach, optimistic
// if anything. The image is width × height pixels.
std::vector<Eigen::Matrix2d> centre_information(const camera::Intrinsicsd& cam, unsigned width,
                                                unsigned height,
                                                const std::vector<sim::PlanarObject>& scene,
                                                const sim::ImageFormation& formation,
                                                const Rigid3d& cam_from_target,
                                                const DotTarget& target,
                                                const std::vector<Eigen::Vector2d>& true_px);

// The Cramér–Rao bound of (px, py, u0, v0, kud): the 5×5 block of the inverse of Σ Jᵀ F J over
// every centre of every view, J the projection's Jacobian at the truth (intrinsics and each
// view's pose, a rotation and a translation about the camera frame) and F the centre's Fisher
// information (centre_information). The covariance of the best unbiased calibration from these
// images' centres.
Eigen::Matrix<double, 5, 5> crb_intrinsics(const camera::Intrinsicsd& cam,
                                           const std::vector<Rigid3d>& poses,
                                           const std::vector<std::vector<Eigen::Vector3d>>& points,
                                           const std::vector<std::vector<Eigen::Matrix2d>>& info);

}  // namespace omni::bench
