// Plain observation structs the axis-calibration estimators take (docs/calibration.md "Inputs").
// No images: the vision part (or a synthetic generator) fills these with detected pixels, so the
// estimators are testable at point level.
//
// Frames: B = the calibration board fixed to the moving part (checkerboard frame), c = an
// auxiliary camera fixed to the base, R = the main camera at zero readings, W_j = static targets.
// Units: pixels, metres, radians (encoder readings as read, before any encoder model).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/camera/intrinsics.hpp"

namespace omni {

/// One auxiliary camera's view of the board at one stage pose.
struct BoardView {
  int camera = 0;      ///< index into OutsideInData::aux_cameras
  int step = 0;        ///< stage-pose id: views with equal step were taken at the same stage pose
  int sweep_axis = 1;  ///< 1: axis 1 rotating (tilt at zero), 2: axis 2 rotating (pan at zero)
  double pan_reading_rad = 0;
  double tilt_reading_rad = 0;
  std::vector<Eigen::Vector2d> corners_px;  ///< one per board point, in board-point order
};

/// The seed's outside-in data (docs/calibration.md "The paper method").
struct OutsideInData {
  std::vector<camera::Intrinsicsd> aux_cameras;  ///< aux camera 0 is the seed's "aux-1"
  std::vector<Eigen::Vector3d> board_points;     ///< X_k in B [m]
  std::vector<BoardView> views;                  ///< both sweeps

  /// The link that carries aux-1 into R: at zero readings the main camera and aux camera
  /// `link_camera` both see one fixed target L (points in L's frame).
  camera::Intrinsicsd main_camera;
  std::vector<Eigen::Vector3d> link_points;      ///< in L [m]
  std::vector<Eigen::Vector2d> link_in_main_px;  ///< main camera's pixels of link_points
  int link_camera = 0;
  std::vector<Eigen::Vector2d> link_in_aux_px;  ///< aux camera link_camera's pixels
};

/// The main camera's view of static target j at one stage pose (inside-out).
struct TargetView {
  int target = 0;  ///< index into InsideOutData::targets
  double pan_reading_rad = 0;
  double tilt_reading_rad = 0;
  std::vector<int> point_ids;              ///< indices into the target's points
  std::vector<Eigen::Vector2d> points_px;  ///< pixels, one per point_ids entry
  /// The image it came from ("" if none): views of one frame share one reading and its error
  /// (one angle correction in the bundle), and messages name it.
  std::string frame;
};

/// Inside-out data: the main camera sees static targets W_j while the stage moves.
struct InsideOutData {
  camera::Intrinsicsd camera;
  std::vector<std::vector<Eigen::Vector3d>> targets;  ///< points of target j in W_j [m]
  std::vector<TargetView> views;
};

}  // namespace omni
