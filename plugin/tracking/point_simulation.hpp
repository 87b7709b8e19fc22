// The closed loop at point level: the true stage model projects the target's points into a
// pinhole camera (no images), the TrackingLoop servos a KinematicStage, and every measured point is
// compared with the truth at its exposure time (docs/tracking.md "Simulations").
//
// Time line of frame k (simulated seconds): exposure at t_cam = t0 + k/fps on the camera clock,
// which is t_stage = t_cam + true_time_offset_s on the stage clock; the observation is ready
// processing_latency_s later, when the loop computes the command; the stage applies it after its
// command latency. Readings arrive at reading_rate_hz. What the loop believes about the offset is
// its own TrackingOptions::angles.time_offset_s.
//
// The observation: the target is visible when it is not occluded, every corner of the board
// projects inside the image by `margin_px`, and the board is seen at less than
// max_obliquity_rad. Its feature (the grid centroid) and reference point are the true points in C
// plus Gaussian noise (lateral σ and depth σ, a stand-in for the pose's covariance).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "core/vision/target.hpp"
#include "plugin/tracking/kinematic_stage.hpp"
#include "plugin/tracking/tracking_report.hpp"
#include "plugin/tracking/trajectory.hpp"

namespace omni::tracking {

struct PointSimulationOptions {
  TwoAxisModel truth;       ///< the stage as it is
  TwoAxisModel calibrated;  ///< the stage as the loop believes it (often == truth)
  servo::PixelIntrinsics intrinsics{7272.7, 7272.7, 1299.0, 969.5};
  int width_px = 2592, height_px = 1944;
  DotTarget target;
  double frame_rate_hz = 30.0;
  double processing_latency_s = 0.010;
  double reading_rate_hz = 100.0;
  double true_time_offset_s = 0.0;  ///< t_stage − t_camera as it really is
  double duration_s = 0.0;          ///< 0: the trajectory's
  double margin_px = 4.0;
  double max_obliquity_rad = 1.2;
  double lateral_sigma_m = 2e-5;
  double depth_sigma_m = 1e-4;
  double pixel_sigma_px = 0.02;
  double start_pan_offset_rad = 0.0;  ///< start aimed at the target plus these offsets
  double start_tilt_offset_rad = 0.0;
  KinematicStageOptions stage;
  TrackingOptions tracking;
  unsigned seed = 1;
};

struct PointSimulationResult {
  TrackingSummary summary;
  std::vector<FrameRecord> records;
};

/// The truth at one frame's exposure, handed to an observer.
struct FrameTruth {
  int frame = 0;
  double t_cam_s = 0, t_stage_s = 0;
  Rigid3d ref_from_cam = Rigid3d::Identity();     ///< at the TRUE angles at exposure
  Rigid3d ref_from_target = Rigid3d::Identity();  ///< the target's true pose
  bool occluded = false;
  /// The stage's rates from its READINGS just before the exposure [rad/s] (what a real
  /// observer knows too: e.g. to expect large image motion).
  double stage_pan_rate_rad_s = 0, stage_tilt_rate_rad_s = 0;
};

/// Makes the observation of a frame; sets `vision_s` to the wall time its vision part took (what
/// a real camera pipeline would spend; rendering excluded).
using ObserveFn = std::function<Observation(const FrameTruth&, double& vision_s)>;

/// The closed loop over the trajectory with any observer. `mode` names it in the summary.
/// Throws InvalidArgument on bad options or if the start cannot be aimed within the limits.
PointSimulationResult run_closed_loop(const Trajectory& trajectory,
                                      const PointSimulationOptions& options,
                                      const ObserveFn& observe, const std::string& mode);

/// The point-level observer described in the file comment.
ObserveFn point_observer(const PointSimulationOptions& options);

/// run_closed_loop with point_observer, mode "point".
PointSimulationResult run_point_simulation(const Trajectory& trajectory,
                                           const PointSimulationOptions& options);

/// The reference-like stage (RIG.md "paper-2024": axis 1 tilted 0.9° from the camera's y, axes
/// 0.3° from perpendicular and 1.5 mm apart, optical centre tens of mm off both, encoder scale
/// error and harmonics) used when no rig file is given.
TwoAxisModel reference_stage_model();

}  // namespace omni::tracking
