#include "core/calibration/calibration_metrics.hpp"

#include <algorithm>
#include <cmath>

namespace omni {

AxisErrors axis_errors(const AxisLine& estimated, const AxisLine& truth) {
  AxisErrors e;
  e.direction_err_deg =
      std::acos(std::clamp(estimated.direction.dot(truth.direction), -1.0, 1.0)) * 180.0 / M_PI;
  e.position_err_mm = estimated.distance_to(truth.point) * 1e3;
  Eigen::Vector3d out = Eigen::Vector3d::UnitZ() - truth.direction * truth.direction.z();
  if (out.norm() < 1e-6) out = truth.direction.unitOrthogonal();
  const Eigen::Vector3d p = truth.point + 2.0 * out.normalized();
  const double a = 30.0 * M_PI / 180.0;
  e.transfer_err_mm = (estimated.motion(a) * p - truth.motion(a) * p).norm() * 1e3;
  return e;
}

double encoder_model_err_deg(const EncoderModel& estimated, const EncoderModel& truth,
                             double lo_rad, double hi_rad) {
  double worst = 0;
  for (int i = 0; i <= 720; ++i) {
    const double r = lo_rad + (hi_rad - lo_rad) * i / 720.0;
    worst = std::max(worst, std::abs(estimated.error_at(r) - truth.error_at(r)));
  }
  return worst * 180.0 / M_PI;
}

}  // namespace omni
