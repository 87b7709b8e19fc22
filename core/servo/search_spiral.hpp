// The search pattern after a loss: an Archimedean spiral of stage angles around the last known
// direction (docs/tracking.md "Loss and search").
//
// In the angles' tangent plane at (pan0, tilt0), with θ ≥ 0 the spiral's turn angle,
//   r(θ) = pitch·θ/(2π),   Δtilt = r·sin θ,   Δpan = r·cos θ / max(cos tilt0, 0.2)
// (the 1/cos tilt keeps the spacing on the sphere even when the camera looks up or down). The
// pitch — the radial spacing of two turns — should be a little smaller than the smaller field of
// view so that consecutive turns overlap. The spiral is traversed at a constant speed along its arc
// (arc length s(θ) = pitch/(4π)·(θ·√(1+θ²) + asinh θ), inverted by Newton), ends at max_radius,
// and every point is clamped into the stage limits.
#pragma once

#include "core/kinematics/two_axis_model.hpp"

namespace omni::servo {

struct SearchSpiralOptions {
  double pitch_rad = 0.17;      ///< radial spacing of turns (≈ 10°) [rad]
  double max_radius_rad = 0.6;  ///< the search stops beyond this (≈ 34°) [rad]
  double speed_rad_s = 0.5;     ///< along-arc speed [rad/s]
  void Check() const;
};

struct SpiralPoint {
  double pan_rad = 0, tilt_rad = 0;
  double pan_rate_rad_s = 0, tilt_rate_rad_s = 0;  ///< feed-forward along the path
  bool finished = false;                           ///< beyond max_radius: the point is the last one
};

class SearchSpiral {
 public:
  SearchSpiral(double pan0_rad, double tilt0_rad, const StageLimits& limits,
               SearchSpiralOptions options = {});

  /// The point `elapsed_s` after the start of the search.
  SpiralPoint at(double elapsed_s) const;
  /// Duration of the whole spiral [s].
  double duration_s() const;
  double centre_pan_rad() const { return pan0_; }
  double centre_tilt_rad() const { return tilt0_; }

 private:
  double theta_at_arc(double s) const;
  SpiralPoint point_at_theta(double theta) const;

  double pan0_, tilt0_;
  StageLimits limits_;
  SearchSpiralOptions options_;
};

}  // namespace omni::servo
