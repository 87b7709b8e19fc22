#include "core/geometry/axis_line_tangent.hpp"

#include <cmath>

#include "core/geometry/axis_line_basis.hpp"

namespace omni {

void pack_axis_line(const AxisLine& line, double* block) {
  for (int i = 0; i < 3; ++i) {
    block[i] = line.direction[i];
    block[3 + i] = line.point[i];
  }
}

std::array<double, kAxisLineParameters> pack_axis_line(const AxisLine& line) {
  std::array<double, kAxisLineParameters> out{};
  pack_axis_line(line, out.data());
  return out;
}

AxisLine unpack_axis_line(const double* block) {
  return AxisLine::make(Eigen::Vector3d(block[0], block[1], block[2]),
                        Eigen::Vector3d(block[3], block[4], block[5]));
}

Eigen::Vector4d axis_line_minus(const AxisLine& y, const AxisLine& x) {
  Eigen::Vector3d b1, b2;
  detail::axis_tangent_basis(x.direction, &b1, &b2);
  // Rotation vector w ⊥ x.n carrying x.n onto y.n.
  const Eigen::Vector3d cross = x.direction.cross(y.direction);
  const double sin_angle = cross.norm();
  const double angle = std::atan2(sin_angle, x.direction.dot(y.direction));
  Eigen::Vector3d w = Eigen::Vector3d::Zero();
  if (sin_angle > 1e-300) {
    w = cross / sin_angle * angle;
  } else if (angle > 1.0) {  // antipodal: any perpendicular axis; use b1
    w = b1 * angle;
  }
  Eigen::Vector4d delta;
  delta[0] = w.dot(b1);
  delta[1] = w.dot(b2);
  Eigen::Vector3d c1, c2;
  detail::transported_basis(b1, b2, w, &c1, &c2);
  const Eigen::Vector3d dp = y.point - x.point;
  delta[2] = dp.dot(c1);
  delta[3] = dp.dot(c2);
  return delta;
}

Eigen::Matrix<double, 6, 4> axis_line_plus_jacobian(const AxisLine& x) {
  // At δ = 0 (docs/model.md): dn = −b2·δ0 + b1·δ1; the point is re-projected onto the plane
  // normal to the new direction, do = n·(b2·o)·δ0 − n·(b1·o)·δ1 + b1·δ2 + b2·δ3.
  Eigen::Vector3d b1, b2;
  detail::axis_tangent_basis(x.direction, &b1, &b2);
  const Eigen::Vector3d& n = x.direction;
  const Eigen::Vector3d& o = x.point;
  Eigen::Matrix<double, 6, 4> j = Eigen::Matrix<double, 6, 4>::Zero();
  j.block<3, 1>(0, 0) = -b2;
  j.block<3, 1>(0, 1) = b1;
  j.block<3, 1>(3, 0) = n * b2.dot(o);
  j.block<3, 1>(3, 1) = -n * b1.dot(o);
  j.block<3, 1>(3, 2) = b1;
  j.block<3, 1>(3, 3) = b2;
  return j;
}

Eigen::Matrix<double, 4, 6> axis_line_minus_jacobian(const AxisLine& x) {
  // At y = x: δ0 = −b2·dn, δ1 = b1·dn, δ2 = b1·do, δ3 = b2·do.
  Eigen::Vector3d b1, b2;
  detail::axis_tangent_basis(x.direction, &b1, &b2);
  Eigen::Matrix<double, 4, 6> j = Eigen::Matrix<double, 4, 6>::Zero();
  j.block<1, 3>(0, 0) = -b2.transpose();
  j.block<1, 3>(1, 0) = b1.transpose();
  j.block<1, 3>(2, 3) = b1.transpose();
  j.block<1, 3>(3, 3) = b2.transpose();
  return j;
}

}  // namespace omni
