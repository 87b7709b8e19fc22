// AxisLine's 4-DoF update as a ceres::Manifold for a packed 6-double block (axis_line_tangent.hpp
// has the packing, Minus and the Jacobians without Ceres).
//
// CAUTION: this header includes Ceres, which includes glog, whose CHECK macro silently replaces
// Catch's CHECK (both are system headers, so no redefinition warning). In a Catch test, include
// this header BEFORE <catch2/catch.hpp>; code that needs only the packing should include
// axis_line_tangent.hpp instead.
#pragma once

#include <ceres/manifold.h>

#include "core/geometry/axis_line.hpp"
#include "core/geometry/axis_line_tangent.hpp"

namespace omni {

/// The line manifold for a packed AxisLine block (ambient 6, tangent 4). Stateless, thread-safe.
/// Plus(x, δ) == pack(unpack(x).plus(δ)); Minus(y, x) == axis_line_minus. Returns false (never
/// throws, as Ceres expects) when an input block is not a valid line.
class AxisLineManifold final : public ceres::Manifold {
 public:
  int AmbientSize() const override { return kAxisLineParameters; }
  int TangentSize() const override { return AxisLine::kDoF; }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override;
  bool PlusJacobian(const double* x, double* jacobian) const override;
  bool Minus(const double* y, const double* x, double* y_minus_x) const override;
  bool MinusJacobian(const double* x, double* jacobian) const override;
};

}  // namespace omni
