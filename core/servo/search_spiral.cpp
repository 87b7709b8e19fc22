#include "core/servo/search_spiral.hpp"

#include <algorithm>
#include <cmath>

#include "core/common/error.hpp"

namespace omni::servo {

namespace {
constexpr double kTwoPi = 6.283185307179586;

// Arc length of r = b·θ from 0 to θ.
double arc_length(double b, double theta) {
  return 0.5 * b * (theta * std::sqrt(1.0 + theta * theta) + std::asinh(theta));
}
}  // namespace

void SearchSpiralOptions::Check() const {
  if (!(pitch_rad > 0.0) || !(max_radius_rad > 0.0) || !(speed_rad_s > 0.0) ||
      !std::isfinite(pitch_rad + max_radius_rad + speed_rad_s)) {
    throw InvalidArgument(
        "SearchSpiralOptions: pitch, max_radius and speed must be finite and > 0");
  }
}

SearchSpiral::SearchSpiral(double pan0_rad, double tilt0_rad, const StageLimits& limits,
                           SearchSpiralOptions options)
    : pan0_(pan0_rad), tilt0_(tilt0_rad), limits_(limits), options_(options) {
  options_.Check();
  if (!std::isfinite(pan0_rad) || !std::isfinite(tilt0_rad)) {
    throw InvalidArgument("SearchSpiral: non-finite centre");
  }
}

double SearchSpiral::theta_at_arc(double s) const {
  const double b = options_.pitch_rad / kTwoPi;
  double theta = std::sqrt(2.0 * s / b);  // large-θ approximation as the start
  for (int i = 0; i < 30; ++i) {
    const double f = arc_length(b, theta) - s;
    const double df = b * std::sqrt(1.0 + theta * theta);
    const double step = f / df;
    theta = std::max(0.0, theta - step);
    if (std::abs(step) < 1e-12) break;
  }
  return theta;
}

SpiralPoint SearchSpiral::point_at_theta(double theta) const {
  const double b = options_.pitch_rad / kTwoPi;
  const double r = b * theta;
  const double stretch = 1.0 / std::max(std::cos(tilt0_), 0.2);
  SpiralPoint p;
  p.pan_rad = pan0_ + stretch * r * std::cos(theta);
  p.tilt_rad = tilt0_ + r * std::sin(theta);
  // d/dθ of the offsets, times dθ/dt = v / (b·√(1+θ²)).
  const double dtheta_dt = options_.speed_rad_s / (b * std::sqrt(1.0 + theta * theta));
  p.pan_rate_rad_s = stretch * b * (std::cos(theta) - theta * std::sin(theta)) * dtheta_dt;
  p.tilt_rate_rad_s = b * (std::sin(theta) + theta * std::cos(theta)) * dtheta_dt;
  const double pan_c = std::clamp(p.pan_rad, limits_.pan_min, limits_.pan_max);
  const double tilt_c = std::clamp(p.tilt_rad, limits_.tilt_min, limits_.tilt_max);
  if (pan_c != p.pan_rad) p.pan_rate_rad_s = 0.0;
  if (tilt_c != p.tilt_rad) p.tilt_rate_rad_s = 0.0;
  p.pan_rad = pan_c;
  p.tilt_rad = tilt_c;
  return p;
}

double SearchSpiral::duration_s() const {
  const double b = options_.pitch_rad / kTwoPi;
  return arc_length(b, options_.max_radius_rad / b) / options_.speed_rad_s;
}

SpiralPoint SearchSpiral::at(double elapsed_s) const {
  const double b = options_.pitch_rad / kTwoPi;
  const double theta_max = options_.max_radius_rad / b;
  if (!(elapsed_s > 0.0)) return point_at_theta(0.0);
  const double theta = theta_at_arc(elapsed_s * options_.speed_rad_s);
  if (theta >= theta_max) {
    SpiralPoint p = point_at_theta(theta_max);
    p.pan_rate_rad_s = p.tilt_rate_rad_s = 0.0;
    p.finished = true;
    return p;
  }
  return point_at_theta(theta);
}

}  // namespace omni::servo
