// Least-squares plane through 3D points by principal component analysis (the seed's section 3.1,
// docs/model.md "Fits").
//
// The plane minimises Σ ((p_i − c)·n)² over unit normals n and points c: c is the centroid and n
// the eigenvector of the scatter matrix Σ (p_i − c)(p_i − c)ᵀ with the smallest eigenvalue.
// Units are whatever the points carry (metres in this project); the frame is the points' frame.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace omni {

struct Plane {
  Eigen::Vector3d normal;    ///< unit; sign: see fit_plane_pca
  Eigen::Vector3d centroid;  ///< mean of the points (a point of the plane)
  double rms_m;              ///< RMS of the points' signed distances to the plane

  /// Signed distance of p to the plane (positive on the side the normal points to).
  double signed_distance(const Eigen::Vector3d& p) const { return normal.dot(p - centroid); }
  /// Orthogonal projection of p onto the plane.
  Eigen::Vector3d project(const Eigen::Vector3d& p) const {
    return p - normal * signed_distance(p);
  }
};

/// PCA plane fit. The normal's sign is chosen so that the points, taken in the given order, turn
/// positively (right-hand rule) about it — for a trajectory of a point rotating about an axis this
/// is the rotation's direction; if the order turns neither way the largest normal component is
/// made positive. Throws InvalidArgument for fewer than 3 points, a non-finite point (naming its
/// index), or points that are (nearly) collinear or coincident, which leave the normal undefined.
Plane fit_plane_pca(const std::vector<Eigen::Vector3d>& points);

}  // namespace omni
