#include "core/servo/time_offset.hpp"

#include <cmath>
#include <limits>

#include "core/common/error.hpp"

namespace omni::servo {

namespace {
struct Scatter {
  double rms_m = std::numeric_limits<double>::infinity();
  int used = 0;
};

Scatter scatter_at(double offset_s, const std::vector<TimedPoint>& points,
                   const AngleHistory& history, const TwoAxisModel& model) {
  std::vector<Eigen::Vector3d> in_ref;
  in_ref.reserve(points.size());
  for (const TimedPoint& p : points) {
    const auto r = history.at_stage_time(p.camera_time_s + offset_s);
    if (!r) continue;
    in_ref.push_back(model.ref_from_cam_readings(r->pan_rad, r->tilt_rad) * p.p_in_cam);
  }
  Scatter s;
  s.used = static_cast<int>(in_ref.size());
  if (s.used < 3) return s;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& q : in_ref) mean += q;
  mean /= s.used;
  double sum = 0.0;
  for (const auto& q : in_ref) sum += (q - mean).squaredNorm();
  s.rms_m = std::sqrt(sum / s.used);
  return s;
}
}  // namespace

TimeOffsetEstimate estimate_time_offset(const std::vector<TimedPoint>& points,
                                        const AngleHistory& history, const TwoAxisModel& model,
                                        double min_offset_s, double max_offset_s) {
  if (!std::isfinite(min_offset_s) || !std::isfinite(max_offset_s) ||
      !(max_offset_s > min_offset_s)) {
    throw InvalidArgument("estimate_time_offset: needs a finite interval min < max");
  }
  if (points.size() < 3) {
    throw InvalidArgument("estimate_time_offset: needs at least 3 frames, got " +
                          std::to_string(points.size()));
  }
  // Grid: 1 ms steps (at most 2000), then golden section in the best cell's neighbourhood.
  const int steps =
      std::min(2000, std::max(10, static_cast<int>((max_offset_s - min_offset_s) / 1e-3)));
  const double h = (max_offset_s - min_offset_s) / steps;
  double best = min_offset_s;
  double best_rms = std::numeric_limits<double>::infinity();
  for (int i = 0; i <= steps; ++i) {
    const double d = min_offset_s + i * h;
    const Scatter s = scatter_at(d, points, history, model);
    if (s.rms_m < best_rms) {
      best_rms = s.rms_m;
      best = d;
    }
  }
  if (!std::isfinite(best_rms)) {
    throw InvalidArgument("estimate_time_offset: fewer than 3 frames have readings at any offset");
  }
  double a = std::max(min_offset_s, best - h), b = std::min(max_offset_s, best + h);
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  double c = b - g * (b - a), d = a + g * (b - a);
  double fc = scatter_at(c, points, history, model).rms_m;
  double fd = scatter_at(d, points, history, model).rms_m;
  for (int it = 0; it < 60 && b - a > 1e-7; ++it) {
    if (fc < fd) {
      b = d;
      d = c;
      fd = fc;
      c = b - g * (b - a);
      fc = scatter_at(c, points, history, model).rms_m;
    } else {
      a = c;
      c = d;
      fc = fd;
      d = a + g * (b - a);
      fd = scatter_at(d, points, history, model).rms_m;
    }
  }
  TimeOffsetEstimate out;
  out.offset_s = 0.5 * (a + b);
  const Scatter s = scatter_at(out.offset_s, points, history, model);
  out.scatter_rms_m = s.rms_m;
  out.frames_used = s.used;
  return out;
}

}  // namespace omni::servo
