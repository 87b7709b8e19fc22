// A rotation axis as a line in space: 4 degrees of freedom.
//
// Invariant: `direction` is a unit vector and `point` is the point of the line nearest to the
// origin of the frame it is expressed in (so point · direction == 0). Construct through make(),
// which normalises and canonicalises and throws omni::InvalidArgument on zero or non-finite input.
// The sign of `direction` is meaningful (right-hand rule of a positive encoder step), so the line
// manifold here is oriented: (direction, point) and (-direction, point) are different axes.
#pragma once

#include <Eigen/Core>

#include "core/geometry/rigid.hpp"

namespace omni {

struct AxisLine {
  /// Degrees of freedom: 2 for the direction on S², 2 for the point in its normal plane.
  static constexpr int kDoF = 4;

  Eigen::Vector3d direction{0, 0, 1};  ///< unit, right-hand rule for positive angles
  Eigen::Vector3d point{0, 0, 0};      ///< nearest point to the origin [m]

  /// Normalises `direction` and moves `any_point` along the line to the point nearest the origin.
  /// Throws InvalidArgument if the direction is zero or anything is not finite.
  static AxisLine make(const Eigen::Vector3d& direction, const Eigen::Vector3d& any_point);

  /// Manifold update (the "plus" of a local parameterisation): delta[0..1] rotate the direction in
  /// its tangent plane (rad), delta[2..3] move the point within the plane normal to the new
  /// direction (m), along the tangent basis carried by the same rotation (smooth in delta; see
  /// axis_line_basis.hpp and docs/model.md). delta == 0 returns *this; the result is canonical
  /// again. Throws InvalidArgument for a non-finite delta. Ceres form: axis_line_manifold.hpp.
  AxisLine plus(const Eigen::Vector4d& delta) const;

  /// The same line expressed in another frame: `b_from_a` applied to a line given in a.
  AxisLine transformed(const Rigid3d& b_from_a) const;

  /// Distance from a point to the line [m].
  double distance_to(const Eigen::Vector3d& p) const;

  /// Rigid motion of rotating by `theta` [rad] about this line.
  Rigid3d motion(double theta) const { return motion_about_line(direction, point, theta); }
};

}  // namespace omni
