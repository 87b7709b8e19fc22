#include "core/geometry/axis_line_manifold.hpp"

#include "core/common/error.hpp"

namespace omni {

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
  try {
    Eigen::Map<Eigen::Matrix<double, 6, 4, Eigen::RowMajor>> j(jacobian);
    j = axis_line_plus_jacobian(unpack_axis_line(x));
    return true;
  } catch (const Error&) {
    return false;
  }
}

bool AxisLineManifold::Minus(const double* y, const double* x, double* y_minus_x) const {
  try {
    Eigen::Map<Eigen::Vector4d> out(y_minus_x);
    out = axis_line_minus(unpack_axis_line(y), unpack_axis_line(x));
    return true;
  } catch (const Error&) {
    return false;
  }
}

bool AxisLineManifold::MinusJacobian(const double* x, double* jacobian) const {
  try {
    Eigen::Map<Eigen::Matrix<double, 4, 6, Eigen::RowMajor>> j(jacobian);
    j = axis_line_minus_jacobian(unpack_axis_line(x));
    return true;
  } catch (const Error&) {
    return false;
  }
}

}  // namespace omni
