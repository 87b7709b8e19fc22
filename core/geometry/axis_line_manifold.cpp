#include "core/geometry/axis_line_manifold.hpp"

#include <Eigen/Geometry>
#include <cmath>

#include "core/common/error.hpp"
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

bool AxisLineManifold::Plus(const double* x, const double* delta, double* x_plus_delta) const {
  try {
    const AxisLine line = unpack_axis_line(x);
    pack_axis_line(line.plus(Eigen::Vector4d(delta[0], delta[1], delta[2], delta[3])),
                   x_plus_delta);
    return true;
  } catch (const Error&) {
    return false;
  }
}

bool AxisLineManifold::PlusJacobian(const double* x, double* jacobian) const {
  AxisLine line;
  try {
    line = unpack_axis_line(x);
  } catch (const Error&) {
    return false;
  }
  // d(n, o)/dδ at δ = 0 (docs/model.md): dn = −b2·δ0 + b1·δ1, do = n·(b2·o)·δ0 − n·(b1·o)·δ1 +
  // b1·δ2 + b2·δ3. Row-major 6×4.
  Eigen::Vector3d b1, b2;
  detail::axis_tangent_basis(line.direction, &b1, &b2);
  const Eigen::Vector3d& n = line.direction;
  const Eigen::Vector3d& o = line.point;
  Eigen::Map<Eigen::Matrix<double, 6, 4, Eigen::RowMajor>> j(jacobian);
  j.setZero();
  j.block<3, 1>(0, 0) = -b2;
  j.block<3, 1>(0, 1) = b1;
  j.block<3, 1>(3, 0) = n * b2.dot(o);
  j.block<3, 1>(3, 1) = -n * b1.dot(o);
  j.block<3, 1>(3, 2) = b1;
  j.block<3, 1>(3, 3) = b2;
  return true;
}

bool AxisLineManifold::Minus(const double* y, const double* x, double* y_minus_x) const {
  try {
    const Eigen::Vector4d d = axis_line_minus(unpack_axis_line(y), unpack_axis_line(x));
    for (int i = 0; i < 4; ++i) y_minus_x[i] = d[i];
    return true;
  } catch (const Error&) {
    return false;
  }
}

bool AxisLineManifold::MinusJacobian(const double* x, double* jacobian) const {
  AxisLine line;
  try {
    line = unpack_axis_line(x);
  } catch (const Error&) {
    return false;
  }
  // d(y ⊟ x)/dy at y = x, row-major 4×6: δ0 = −b2·dn, δ1 = b1·dn, δ2 = b1·do, δ3 = b2·do.
  Eigen::Vector3d b1, b2;
  detail::axis_tangent_basis(line.direction, &b1, &b2);
  Eigen::Map<Eigen::Matrix<double, 4, 6, Eigen::RowMajor>> j(jacobian);
  j.setZero();
  j.block<1, 3>(0, 0) = -b2.transpose();
  j.block<1, 3>(1, 0) = b1.transpose();
  j.block<1, 3>(2, 3) = b1.transpose();
  j.block<1, 3>(3, 3) = b2.transpose();
  return true;
}

}  // namespace omni
