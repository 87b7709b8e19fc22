#include "core/geometry/plane_fit.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <sstream>

#include "core/common/error.hpp"
#include "core/geometry/fit_checks.hpp"

namespace omni {

Plane fit_plane_pca(const std::vector<Eigen::Vector3d>& points) {
  detail::require_points(points, 3, "fit_plane_pca");
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& p : points) centroid += p;
  centroid /= static_cast<double>(points.size());

  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const auto& p : points) {
    const Eigen::Vector3d d = p - centroid;
    scatter += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
  const Eigen::Vector3d ev = eig.eigenvalues();  // ascending
  // The two in-plane spreads must both be clearly non-zero, else the plane is undefined.
  if (!(ev[1] > 1e-20 * std::max(1.0, ev[2]) && ev[1] > 1e-12 * ev[2])) {
    std::ostringstream msg;
    msg << "fit_plane_pca: the " << points.size()
        << " points are collinear or coincident (scatter eigenvalues " << ev.transpose()
        << "), no unique plane";
    throw InvalidArgument(msg.str());
  }
  Plane plane;
  plane.centroid = centroid;
  plane.normal = eig.eigenvectors().col(0).normalized();

  // Orientation: the sum of consecutive cross products (the polygon's vector area, relative to the
  // centroid) points along the turning direction.
  Eigen::Vector3d turning = Eigen::Vector3d::Zero();
  for (size_t i = 0; i + 1 < points.size(); ++i) {
    turning += (points[i] - centroid).cross(points[i + 1] - centroid);
  }
  const double along = turning.dot(plane.normal);
  if (std::abs(along) > 1e-9 * turning.norm() && along != 0.0) {
    if (along < 0) plane.normal = -plane.normal;
  } else {  // the order turns neither way (e.g. a zig-zag): largest component positive
    Eigen::Index k = 0;
    plane.normal.cwiseAbs().maxCoeff(&k);
    if (plane.normal[k] < 0) plane.normal = -plane.normal;
  }

  double ss = 0;
  for (const auto& p : points) ss += std::pow(plane.signed_distance(p), 2);
  plane.rms_m = std::sqrt(ss / static_cast<double>(points.size()));
  return plane;
}

}  // namespace omni
