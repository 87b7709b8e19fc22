// A measured point as the session reports it: the project's one measured-point record
// (core/measure/measured_point.hpp, in the reference frame R) plus the same point expressed in the
// session's output frame (ref or a user frame; session_config.hpp).
//
// Units are SI: metres, square metres, radians, seconds. The faces convert to mm and degrees.
#pragma once

#include <Eigen/Core>
#include <string>

#include "core/measure/measured_point.hpp"

namespace omni {

struct FramedPoint {
  MeasuredPoint in_ref;  ///< the measurement as core/measure made it (R)
  Eigen::Vector3d p_in_frame = Eigen::Vector3d::Zero();              ///< [m]
  Eigen::Matrix3d covariance_in_frame_m2 = Eigen::Matrix3d::Zero();  ///< R·Σ·Rᵀ [m²]
  std::string frame_name = "ref";

  /// I++ quality Q (0 good ... 100 bad): 0 for a successful measurement.
  double quality() const { return in_ref.ok() ? 0.0 : 100.0; }
};

}  // namespace omni
