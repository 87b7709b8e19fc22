// Tangent bases of AxisLine's manifold (internal to core/geometry; not an API).
#pragma once

#include <Eigen/Core>
#include <cmath>

#include "core/geometry/rigid.hpp"

namespace omni::detail {

/// Two unit vectors (b1, b2) with (n, b1, b2) right-handed orthonormal: b1 = n × h / |n × h| with
/// h = x̂ unless |n_x| ≥ 0.9 (then ŷ), b2 = n × b1. A fixed choice per n; AxisLine::plus at n uses
/// it for δ, so the tangent coordinates at a given line are well defined.
inline void axis_tangent_basis(const Eigen::Vector3d& n, Eigen::Vector3d* b1, Eigen::Vector3d* b2) {
  const Eigen::Vector3d helper =
      std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  *b1 = n.cross(helper).normalized();
  *b2 = n.cross(*b1);
}

/// The basis (b1, b2) carried by the rotation with rotation vector w (|w| = angle [rad]): the
/// point update of AxisLine::plus uses it so that plus is smooth in δ.
inline void transported_basis(const Eigen::Vector3d& b1, const Eigen::Vector3d& b2,
                              const Eigen::Vector3d& w, Eigen::Vector3d* c1, Eigen::Vector3d* c2) {
  const double angle = w.norm();
  if (angle > 0) {
    const Eigen::Matrix3d r = rotation_about<double>(w / angle, angle);
    *c1 = r * b1;
    *c2 = r * b2;
  } else {
    *c1 = b1;
    *c2 = b2;
  }
}

}  // namespace omni::detail
