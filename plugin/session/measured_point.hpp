// The measured-point record the session API returns (ARCHITECTURE.md "The measure-point API").
//
// PROVISIONAL: core/measure (issue 4) is to own the project's one measured-point type. Until it
// lands this minimal record stands in; when core/measure defines its MeasuredPoint, this header
// becomes an alias of it and the faces (C ABI, I++ server) keep their field mapping.
//
// Units are SI inside the library: metres, square metres, radians. The faces convert to mm and
// degrees at their edge.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>

namespace omni {

struct MeasuredPoint {
  /// The target's reference point in the output frame named by `frame_name` [m].
  Eigen::Vector3d p_in_frame = Eigen::Vector3d::Zero();
  /// 3×3 covariance of p_in_frame [m²] (MATH.md "Measured point and its uncertainty").
  Eigen::Matrix3d cov_m2 = Eigen::Matrix3d::Zero();
  /// Encoder angles at exposure time (readings, after the encoder model) [rad].
  double pan_rad = 0;
  double tilt_rad = 0;
  /// Exposure time, seconds since the Unix epoch.
  double timestamp_s = 0;
  double reprojection_rms_px = 0;
  int dots_used = 0;
  std::int64_t frame_id = -1;
  /// "ref" (the reference frame R = C(0,0)) or the name of a user frame.
  std::string frame_name = "ref";
  /// I++ quality: 0 good ... 100 bad.
  double quality = 0;
};

}  // namespace omni
