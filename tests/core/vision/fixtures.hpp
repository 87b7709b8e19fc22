// Shared helpers for the vision tests and benches: the reference rig's main camera, targets,
// poses.
#pragma once

#include <Eigen/Geometry>
#include <cmath>

#include "core/camera/intrinsics.hpp"
#include "core/geometry/rigid.hpp"
#include "core/sim/render.hpp"
#include "core/vision/checkerboard.hpp"
#include "core/vision/target.hpp"

namespace omni::test {

/// The reference rig's main camera (docs/simulation.md "paper-2024"): 2592×1944, 2.2 µm pixels,
/// 16 mm lens, kud 0.08.
inline camera::Intrinsicsd paper_camera() {
  return camera::Intrinsicsd{7272.7, 7272.7, 1299.3, 969.6, 0.08, -0.0799};
}
constexpr unsigned kPaperWidth = 2592;
constexpr unsigned kPaperHeight = 1944;

/// A wide 6 mm lens on the same sensor (fx ≈ 2727 px): the whole target fits at 0.3 m.
inline camera::Intrinsicsd wide_camera() {
  return camera::Intrinsicsd{2727.3, 2727.3, 1297.1, 973.4, 0.05, -0.0499};
}

/// Pose of a plane whose point `centre` (in the plane's frame, z = 0) the camera sees at
/// (x_m, y_m, z_m), tilted by `tilt_rad` about an axis in the plane at `axis_angle_rad` from its
/// x axis and rotated in-plane by `spin_rad` (about the plane's normal, through `centre`).
inline Rigid3d plane_view(const Eigen::Vector3d& centre, double z_m, double tilt_rad,
                          double axis_angle_rad, double spin_rad, double x_m = 0, double y_m = 0) {
  const Eigen::Vector3d axis(std::cos(axis_angle_rad), std::sin(axis_angle_rad), 0);
  const Eigen::Matrix3d r =
      Eigen::AngleAxisd(tilt_rad, axis).toRotationMatrix() *
      Eigen::AngleAxisd(spin_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Rigid3d cam_from_target = Rigid3d::Identity();
  cam_from_target.linear() = r;
  cam_from_target.translation() = Eigen::Vector3d(x_m, y_m, z_m) - r * centre;
  return cam_from_target;
}

/// Target pose looking at the target's centre from `z_m` (plane_view of its centre).
inline Rigid3d view(const DotTarget& t, double z_m, double tilt_rad, double axis_angle_rad,
                    double spin_rad, double x_m = 0, double y_m = 0) {
  const Eigen::Vector3d centre((t.cols - 1) * t.pitch_m / 2, (t.rows - 1) * t.pitch_m / 2, 0);
  return plane_view(centre, z_m, tilt_rad, axis_angle_rad, spin_rad, x_m, y_m);
}

/// Board pose looking at the centre of the board's inner corners from `z_m` (plane_view).
inline Rigid3d view(const Checkerboard& b, double z_m, double tilt_rad, double axis_angle_rad,
                    double spin_rad) {
  const Eigen::Vector3d centre(0.5 * (b.inner_cols - 1) * b.square_m,
                               0.5 * (b.inner_rows - 1) * b.square_m, 0);
  return plane_view(centre, z_m, tilt_rad, axis_angle_rad, spin_rad);
}

}  // namespace omni::test
