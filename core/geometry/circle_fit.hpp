// Circle fits in 2D and in 3D (the seed's section 3.3, docs/model.md "Fits").
//
// Kåsa's algebraic fit (the seed's eq. 9) minimises U = Σ (‖p_i − c‖² − r²)², a linear
// least-squares problem: cheap and exact on noise-free data, but biased towards small radii on
// short arcs. The geometric fit minimises Σ (‖p_i − c‖ − r)², the orthogonal distances, by
// Levenberg–Marquardt started from Kåsa (or a given circle); it is the maximum-likelihood fit under
// isotropic Gaussian noise. The 3D fit is the seed's: PCA plane, project into it, fit in 2D, lift
// the centre back. Units: the points' units (metres in this project); frames: the points' frame.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace omni {

struct Circle2 {
  Eigen::Vector2d center;
  double radius;
  double rms;  ///< RMS of the orthogonal distances ‖p_i − c‖ − r (for either method)
};

/// Kåsa's algebraic circle fit, the seed's eq. (9). Throws InvalidArgument for fewer than 3
/// points, a non-finite point, or collinear/coincident points.
Circle2 fit_circle_kasa(const std::vector<Eigen::Vector2d>& pts);

/// Geometric (orthogonal-distance) circle fit. `initial` (may be null: Kåsa's fit is used) is
/// the starting circle. Throws as fit_circle_kasa, and InvalidArgument for a non-finite or
/// non-positive initial radius.
Circle2 fit_circle_geometric(const std::vector<Eigen::Vector2d>& pts,
                             const Circle2* initial = nullptr);

enum class CircleMethod { Kasa, Geometric };

struct Circle3 {
  Eigen::Vector3d center;
  Eigen::Vector3d normal;  ///< unit normal of the circle's plane, oriented as in fit_plane_pca
  double radius;
  double rms_m;  ///< RMS 3D distance of the points to the fitted circle (in- and out-of-plane)
};

/// 3D circle the seed's way: PCA plane (fit_plane_pca), project the points into it, fit a 2D
/// circle with `method`, lift the centre back. The normal points so that the points, in the given
/// order, turn positively about it (for a trajectory rotating about an axis: the axis direction).
/// Throws InvalidArgument as fit_plane_pca and the 2D fits do.
Circle3 fit_circle_3d(const std::vector<Eigen::Vector3d>& pts, CircleMethod method);

}  // namespace omni
