// Estimating the camera–stage time offset (docs/tracking.md "Estimating the offset").
//
// Look at a STATIC target while the stage moves (a pan sweep back and forth at a steady rate is
// best: the offset then shows as a position error proportional to the rate). For a trial offset δ
// every frame's point is carried into R with the readings at t_camera + δ,
//   p_R,i(δ) = ref_from_cam(readings(t_cam,i + δ)) · p_in_cam,i,
// and the right δ is the one for which these points agree best: it minimises the scatter
// Σ_i |p_R,i(δ) − mean(p_R(δ))|². A grid over [min, max] finds the basin, a golden-section search
// refines it. Precision: about σ_p / (|ṗ| · √N) for point noise σ_p and apparent speed |ṗ| = rate ·
// distance. Frames whose readings are missing at some trial δ are skipped for that δ; fewer than
// 3 usable frames throw InvalidArgument.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "core/kinematics/two_axis_model.hpp"
#include "core/servo/angle_history.hpp"

namespace omni::servo {

struct TimedPoint {
  double camera_time_s = 0;           ///< exposure, camera clock [s]
  Eigen::Vector3d p_in_cam{0, 0, 1};  ///< the static target's point in C [m]
};

struct TimeOffsetEstimate {
  double offset_s = 0;       ///< t_stage − t_camera
  double scatter_rms_m = 0;  ///< rms distance of the points from their mean at that offset
  int frames_used = 0;
};

/// Searches δ ∈ [min_offset_s, max_offset_s]. `history` supplies the readings (its own offset is
/// ignored); `model` turns readings into ref_from_cam.
TimeOffsetEstimate estimate_time_offset(const std::vector<TimedPoint>& points,
                                        const AngleHistory& history, const TwoAxisModel& model,
                                        double min_offset_s = -0.2, double max_offset_s = 0.2);

}  // namespace omni::servo
