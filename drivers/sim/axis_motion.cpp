#include "drivers/sim/axis_motion.hpp"

#include <algorithm>
#include <cmath>

namespace omni::drivers {

void AxisMotion::move_to(double target_rad) {
  velocity_mode_ = false;
  target_ = target_rad;
  arrived_ = false;
  at_limit_ = false;
}

void AxisMotion::set_rate(double rate_rad_s) {
  velocity_mode_ = true;
  rate_ = std::clamp(rate_rad_s, -limits_.max_speed_rad_s, limits_.max_speed_rad_s);
  at_limit_ = false;
}

void AxisMotion::halt() {
  v_ = 0;
  rate_ = 0;
  target_ = x_;
  arrived_ = true;
  velocity_mode_ = false;
}

void AxisMotion::place(double x_rad) {
  x_ = x_rad;
  target_ = x_rad;
  v_ = 0;
  rate_ = 0;
  arrived_ = true;
  velocity_mode_ = false;
  at_limit_ = false;
}

bool AxisMotion::moving() const {
  if (velocity_mode_) return rate_ != 0.0 || v_ != 0.0;
  return !arrived_;
}

void AxisMotion::step(double dt_s) {
  if (stuck_ || dt_s <= 0) {
    v_ = 0;
    return;
  }
  const double a = limits_.accel_rad_s2;
  const double dv = a * dt_s;
  if (velocity_mode_) {
    const double v_new = std::clamp(rate_, v_ - dv, v_ + dv);
    double x_new = x_ + 0.5 * (v_ + v_new) * dt_s;
    v_ = v_new;
    if (std::abs(v_) < 1e-12 && rate_ == 0.0) v_ = 0;
    if (x_new <= limits_.travel.min_rad || x_new >= limits_.travel.max_rad) {
      x_new = std::clamp(x_new, limits_.travel.min_rad, limits_.travel.max_rad);
      v_ = 0;
      rate_ = 0;
      at_limit_ = true;
    }
    x_ = x_new;
    return;
  }
  if (arrived_) return;
  // Work along the direction to the target: D ≥ 0 the distance left, u the speed towards it.
  const double d = target_ - x_;
  const double dir = d >= 0 ? 1.0 : -1.0;
  const double dist = std::abs(d);
  const double u = v_ * dir;
  // Braking curve: the largest u' such that, after this step's trapezoidal update
  // D' = D − (u + u')·dt/2, a constant deceleration a still stops exactly at the target
  // (u'² = 2·a·D'). The trapezoid rule integrates constant deceleration exactly, so once on the
  // curve the axis arrives with zero speed at the time the continuous trapezoid profile predicts.
  const double c = 2.0 * a * dist - a * dt_s * u;
  const double u_curve = c > 0 ? 0.5 * (-a * dt_s + std::sqrt(a * a * dt_s * dt_s + 4.0 * c)) : 0.0;
  const double u_new = std::clamp(std::min(limits_.speed_rad_s, u_curve), u - dv, u + dv);
  const double dist_new = dist - 0.5 * (u + u_new) * dt_s;
  if (dist_new <= 1e-12 || (u_new <= 0 && dist_new < 1e-9)) {
    x_ = target_;  // arrived (or would overshoot within this step)
    v_ = 0;
    arrived_ = true;
    return;
  }
  x_ = target_ - dir * dist_new;
  v_ = dir * u_new;
}

}  // namespace omni::drivers
