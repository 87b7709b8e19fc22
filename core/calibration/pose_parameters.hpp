// A rigid motion as a 6-double parameter block: angle-axis rotation (3, rad) then translation
// (3, m): b_from_a(p) = R(aa)·p + t. Templated for Ceres Jets; the small-angle branch is
// ceres::AngleAxisRotatePoint's.
#pragma once

#include <ceres/rotation.h>

#include <array>

#include "core/geometry/rigid.hpp"

namespace omni {

constexpr int kPoseParameters = 6;

template <typename T>
Vec3<T> apply_pose(const T* pose, const Vec3<T>& p) {
  const T in[3] = {p.x(), p.y(), p.z()};
  T out[3];
  ceres::AngleAxisRotatePoint(pose, in, out);
  return Vec3<T>(out[0] + pose[3], out[1] + pose[4], out[2] + pose[5]);
}

/// The pose block as a rigid transform on any scalar.
template <typename T>
Rigid3<T> pose_transform(const T* pose) {
  T rot[9];
  ceres::AngleAxisToRotationMatrix(pose, ceres::ColumnMajorAdapter3x3(rot));
  Rigid3<T> m = Rigid3<T>::Identity();
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) m.linear()(r, c) = rot[c * 3 + r];
  m.translation() = Vec3<T>(pose[3], pose[4], pose[5]);
  return m;
}

inline Rigid3d pose_from_parameters(const double* pose) { return pose_transform<double>(pose); }

inline std::array<double, kPoseParameters> pose_parameters(const Rigid3d& m) {
  const Eigen::Matrix3d r = m.linear();
  std::array<double, kPoseParameters> out{};
  ceres::RotationMatrixToAngleAxis(ceres::ColumnMajorAdapter3x3(r.data()), out.data());
  out[3] = m.translation().x();
  out[4] = m.translation().y();
  out[5] = m.translation().z();
  return out;
}

}  // namespace omni
