// AxisLine's 4-DoF update as a ceres::Manifold, and packing an AxisLine into a 6-double parameter
// block [n_x, n_y, n_z, o_x, o_y, o_z] (unit direction, canonical point). docs/model.md "The axis
// line and its manifold".
//
// Plus(x, δ) == pack(unpack(x).plus(δ)) (AxisLine::plus: δ[0..1] rotate the direction within its
// tangent plane [rad], δ[2..3] move the point within the plane normal to the direction [m]).
// Minus(y, x) is its exact inverse: x ⊞ (y ⊟ x) == y for every y except the antipodal direction
// (y.n == −x.n), where the rotation axis is not unique and a fixed perpendicular is used.
#pragma once

#include <ceres/manifold.h>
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

/// The line manifold for a packed AxisLine block (ambient 6, tangent 4). Thread-safe, stateless.
/// Returns false (never throws, as Ceres expects) when the input block is not a valid line.
class AxisLineManifold final : public ceres::Manifold {
 public:
  int AmbientSize() const override { return kAxisLineParameters; }
  int TangentSize() const override { return AxisLine::kDoF; }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override;
  bool PlusJacobian(const double* x, double* jacobian) const override;
  bool Minus(const double* y, const double* x, double* y_minus_x) const override;
  bool MinusJacobian(const double* x, double* jacobian) const override;
};

/// y ⊟ x on AxisLine values (the Minus above): x.plus(axis_line_minus(y, x)) == y.
Eigen::Vector4d axis_line_minus(const AxisLine& y, const AxisLine& x);

}  // namespace omni
