// The camera projection of ViSP's perspective model with one radial distortion term, on any scalar
// so that Ceres Jets flow through it (docs/calibration.md "Camera model").
//
// A point p_in_cam = (X, Y, Z) in the camera frame (x right, y down, z forward; metres) maps to
//   x = X/Z, y = Y/Z, r² = x² + y²
//   u = u0 + px·x·(1 + kud·r²),   v = v0 + py·y·(1 + kud·r²)          [pixels]
// exactly vpMeterPixelConversion::convertPoint with
// vpCameraParameters::perspectiveProjWithDistortion (ViSP 3.5; checked in
// tests/core/calibration/projection_test.cpp). `kdu` is ViSP's inverse term (pixel -> metre), kept
// alongside so that a camera round-trips through ViSP's XML; the projection never uses it. Points
// with Z <= 0 are not rejected here (this runs inside solvers); callers that need it check `Z > 0`
// themselves.
#pragma once

#include <Eigen/Core>
#include <array>

#include "core/geometry/rigid.hpp"

namespace omni {

/// Intrinsics in ViSP's model with distortion. Invariant (checked by validate()): px, py > 0 and
/// everything finite.
struct PinholeKud {
  static constexpr int kNumParameters = 5;  ///< px, py, u0, v0, kud (the projection's parameters)

  double px = 1000.0;  ///< focal length in pixel widths
  double py = 1000.0;  ///< focal length in pixel heights
  double u0 = 320.0;   ///< principal point [px]
  double v0 = 240.0;   ///< principal point [px]
  double kud = 0.0;    ///< undistorted -> distorted radial term (used by project())
  double kdu = 0.0;    ///< distorted -> undistorted radial term (ViSP's inverse; not used here)

  /// The projection's parameters in the order px, py, u0, v0, kud.
  std::array<double, kNumParameters> parameters() const { return {px, py, u0, v0, kud}; }
  /// Throws omni::InvalidArgument naming the bad value.
  void validate() const;
  /// Fits kdu to the current kud by least squares over the image disc of radius `max_radius_px`
  /// around the principal point, so that undistort(distort(x)) ≈ x (ViSP's pixel->metre map).
  double fitted_kdu(double max_radius_px) const;
};

/// Pixel of `p_in_cam` for parameters `k` = (px, py, u0, v0, kud).
template <typename T>
Eigen::Matrix<T, 2, 1> project_point(const T* k, const Vec3<T>& p_in_cam) {
  const T x = p_in_cam.x() / p_in_cam.z();
  const T y = p_in_cam.y() / p_in_cam.z();
  const T f = T(1) + k[4] * (x * x + y * y);
  return Eigen::Matrix<T, 2, 1>(k[2] + k[0] * x * f, k[3] + k[1] * y * f);
}

/// The same with the intrinsics as a value (double only).
inline Eigen::Vector2d project_point(const PinholeKud& cam, const Eigen::Vector3d& p_in_cam) {
  const auto k = cam.parameters();
  return project_point<double>(k.data(), p_in_cam);
}

/// Normalised undistorted image coordinates (x, y) of a pixel by inverting project() exactly
/// (fixed-point iterations on kud; converges for |kud·r²| < 0.5).
Eigen::Vector2d normalized_from_pixel(const PinholeKud& cam, const Eigen::Vector2d& pixel);

}  // namespace omni
