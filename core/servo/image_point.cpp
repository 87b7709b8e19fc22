#include "core/servo/image_point.hpp"

#include <cmath>
#include <string>

#include "core/common/error.hpp"

namespace omni::servo {

namespace {
void check_depth(const Eigen::Vector3d& p_in_cam) {
  if (!p_in_cam.allFinite() || !(p_in_cam.z() > 0.0)) {
    throw InvalidArgument(
        "servo: image point needs a finite point in front of the camera, got Z = " +
        std::to_string(p_in_cam.z()) + " m");
  }
}
}  // namespace

void PixelIntrinsics::Check() const {
  if (!(fx > 0.0) || !(fy > 0.0) || !std::isfinite(fx) || !std::isfinite(fy) ||
      !std::isfinite(u0) || !std::isfinite(v0)) {
    throw InvalidArgument("servo: intrinsics need fx, fy > 0 and finite u0, v0 (fx = " +
                          std::to_string(fx) + ", fy = " + std::to_string(fy) + ")");
  }
}

Eigen::Vector2d project(const PixelIntrinsics& k, const Eigen::Vector3d& p_in_cam) {
  if (!p_in_cam.allFinite() || !(p_in_cam.z() > 0.0)) {
    throw NotVisibleError("servo: point behind the camera (Z = " + std::to_string(p_in_cam.z()) +
                          " m)");
  }
  return {k.u0 + k.fx * p_in_cam.x() / p_in_cam.z(), k.v0 + k.fy * p_in_cam.y() / p_in_cam.z()};
}

Eigen::Matrix<double, 2, 6> interaction_matrix_px(const PixelIntrinsics& k,
                                                  const Eigen::Vector3d& p_in_cam) {
  check_depth(p_in_cam);
  const double z = p_in_cam.z();
  const double x = p_in_cam.x() / z;
  const double y = p_in_cam.y() / z;
  Eigen::Matrix<double, 2, 6> l;
  l << -1.0 / z, 0.0, x / z, x * y, -(1.0 + x * x), y,  //
      0.0, -1.0 / z, y / z, 1.0 + y * y, -x * y, -x;
  l.row(0) *= k.fx;
  l.row(1) *= k.fy;
  return l;
}

Eigen::Matrix<double, 2, 3> projection_jacobian_px(const PixelIntrinsics& k,
                                                   const Eigen::Vector3d& p_in_cam) {
  check_depth(p_in_cam);
  const double z = p_in_cam.z();
  const double x = p_in_cam.x() / z;
  const double y = p_in_cam.y() / z;
  Eigen::Matrix<double, 2, 3> p;
  p << k.fx / z, 0.0, -k.fx * x / z,  //
      0.0, k.fy / z, -k.fy * y / z;
  return p;
}

}  // namespace omni::servo
