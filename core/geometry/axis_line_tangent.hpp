// AxisLine as a 6-double parameter block and the calculus of its 4-DoF update, without Ceres
// (docs/model.md "The axis line and its manifold"). The ceres::Manifold built on these is in
// axis_line_manifold.hpp.
//
// Block layout: [n_x, n_y, n_z, o_x, o_y, o_z] (unit direction, canonical point [m]).
// Plus is AxisLine::plus: δ[0..1] rotate the direction within its tangent plane [rad], δ[2..3]
// move the point within the plane normal to the direction [m]. Minus is its exact inverse:
// x.plus(axis_line_minus(y, x)) == y for every y except the antipodal direction (y.n == −x.n),
// where the rotation axis is not unique and a fixed perpendicular is used.
#pragma once

#include <Eigen/Core>
#include <array>

#include "core/geometry/axis_line.hpp"

namespace omni {

/// Size of a packed AxisLine parameter block.
constexpr int kAxisLineParameters = 6;

/// Writes `line` into block[0..5] (direction, then point).
void pack_axis_line(const AxisLine& line, double* block);
std::array<double, kAxisLineParameters> pack_axis_line(const AxisLine& line);

/// Reads block[0..5]; normalises and canonicalises (AxisLine::make). Throws InvalidArgument for a
/// zero or non-finite direction or a non-finite point.
AxisLine unpack_axis_line(const double* block);

/// y ⊟ x: the update δ with x.plus(δ) == y.
Eigen::Vector4d axis_line_minus(const AxisLine& y, const AxisLine& x);

/// d pack(x.plus(δ)) / dδ at δ = 0 (6×4).
Eigen::Matrix<double, 6, 4> axis_line_plus_jacobian(const AxisLine& x);

/// d axis_line_minus(y, x) / d pack(y) at y = x (4×6); axis_line_minus_jacobian(x) ·
/// axis_line_plus_jacobian(x) == I₄.
Eigen::Matrix<double, 4, 6> axis_line_minus_jacobian(const AxisLine& x);

}  // namespace omni
