#include "core/geometry/axis_line.hpp"

#include <cmath>
#include <sstream>

#include "core/common/error.hpp"
#include "core/geometry/axis_line_basis.hpp"

namespace omni {
namespace {

bool all_finite(const Eigen::Vector3d& v) { return v.allFinite(); }

}  // namespace

AxisLine AxisLine::make(const Eigen::Vector3d& direction, const Eigen::Vector3d& any_point) {
  if (!all_finite(direction) || !all_finite(any_point)) {
    std::ostringstream msg;
    msg << "AxisLine: non-finite input (direction " << direction.transpose() << ", point "
        << any_point.transpose() << ")";
    throw InvalidArgument(msg.str());
  }
  const double len = direction.norm();
  if (!(len > 1e-12)) {
    throw InvalidArgument("AxisLine: zero direction vector");
  }
  AxisLine line;
  line.direction = direction / len;
  line.point = any_point - line.direction * line.direction.dot(any_point);
  return line;
}

AxisLine AxisLine::plus(const Eigen::Vector4d& delta) const {
  if (!delta.allFinite()) {
    std::ostringstream msg;
    msg << "AxisLine::plus: non-finite update (" << delta.transpose() << ")";
    throw InvalidArgument(msg.str());
  }
  Eigen::Vector3d b1, b2;
  detail::axis_tangent_basis(direction, &b1, &b2);
  const Eigen::Vector3d w = delta[0] * b1 + delta[1] * b2;  // rotation vector, normal to direction
  const double angle = w.norm();
  Eigen::Vector3d n = direction;
  if (angle > 0) {
    n = rotation_about<double>(w / angle, angle) * direction;
  }
  // The point moves in the tangent basis carried along by the same rotation, so that the update is
  // smooth in delta (a basis recomputed from n would jump where the helper axis switches).
  Eigen::Vector3d c1, c2;
  detail::transported_basis(b1, b2, w, &c1, &c2);
  return make(n, point + delta[2] * c1 + delta[3] * c2);
}

AxisLine AxisLine::transformed(const Rigid3d& b_from_a) const {
  return make(b_from_a.linear() * direction, b_from_a * point);
}

double AxisLine::distance_to(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d d = p - point;
  return (d - direction * direction.dot(d)).norm();
}

}  // namespace omni
