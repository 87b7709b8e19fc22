#include "plugin/tracking/tracked_point.hpp"

#include <cmath>

#include "core/common/error.hpp"
#include "core/measure/point_measurement.hpp"

namespace omni::tracking {

MeasuredPoint tracked_point(const Calibration& calibration, const FrameResult& frame,
                            const Observation& obs, const Eigen::Vector3d& q_in_target,
                            double time_sigma_s) {
  if (!(time_sigma_s >= 0.0) || !std::isfinite(time_sigma_s)) {
    throw InvalidArgument("tracked_point: time_sigma_s must be finite and >= 0");
  }
  MeasuredPoint p;
  p.frame_id = frame.frame_id;
  p.time_s = frame.exposure_time_s;
  p.pan_reading_rad = frame.pan_reading_rad;
  p.tilt_reading_rad = frame.tilt_reading_rad;
  if (!frame.measured) {
    p.status = MeasureStatus::kNotVisible;
    p.message = frame.note.empty() ? "target not seen" : frame.note;
    return p;
  }
  if (!obs.pose) {
    p.status = MeasureStatus::kPoseFailed;
    p.message = "the observation has no pose to propagate";
    return p;
  }
  PointJacobians j;
  p = measure_point(calibration, frame.pan_reading_rad, frame.tilt_reading_rad,
                    obs.pose->cam_from_target, obs.pose->covariance, q_in_target, &j);
  const Eigen::Vector2d timing_sigma_rad(frame.pan_rate_rad_s * time_sigma_s,
                                         frame.tilt_rate_rad_s * time_sigma_s);
  const Eigen::Matrix3d timing =
      j.angles * timing_sigma_rad.cwiseAbs2().asDiagonal() * j.angles.transpose();
  p.covariance_angles_m2 += timing;
  p.covariance_m2 += timing;
  p.frame_id = frame.frame_id;
  p.time_s = frame.exposure_time_s;
  p.reprojection_rms_px = obs.pose->reprojection_rms_px;
  p.dots_used = obs.pose->dots_used;
  return p;
}

}  // namespace omni::tracking
