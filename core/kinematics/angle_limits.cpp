#include "core/kinematics/angle_limits.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/common/error.hpp"
#include "core/kinematics/encoder_model.hpp"

namespace omni {

void check_angle_interval(double min_rad, double max_rad, const char* what) {
  if (!std::isfinite(min_rad) || !std::isfinite(max_rad) || min_rad > max_rad) {
    std::ostringstream os;
    os << what << ": limits [" << min_rad << ", " << max_rad << "] rad are not a finite interval";
    throw InvalidArgument(os.str());
  }
}

namespace {

// The model is monotonic (a near-identity), so the ends map to the ends; min/max keep the interval
// ordered even so.
template <class To, class From, class Map>
AngleInterval<To> map_ends(const AngleInterval<From>& in, Map map) {
  const auto end = [&](double x) { return std::abs(x) > kUnlimitedEndRad ? x : map(x); };
  const double a = end(in.min_rad), b = end(in.max_rad);
  AngleInterval<To> out;
  out.min_rad = std::min(a, b);
  out.max_rad = std::max(a, b);
  return out;
}

}  // namespace

TrueAngleInterval true_interval(const ReadingInterval& readings, const EncoderModel& encoder) {
  return map_ends<TrueAnglesTag>(readings, [&](double r) { return encoder.true_from_reading(r); });
}

ReadingInterval reading_interval(const TrueAngleInterval& angles, const EncoderModel& encoder) {
  return map_ends<EncoderReadingsTag>(angles,
                                      [&](double t) { return encoder.reading_from_true(t); });
}

TrueAngleLimits true_limits(const ReadingLimits& readings, const EncoderModel& pan_encoder,
                            const EncoderModel& tilt_encoder) {
  return {true_interval(readings.pan, pan_encoder), true_interval(readings.tilt, tilt_encoder)};
}

ReadingLimits reading_limits(const TrueAngleLimits& angles, const EncoderModel& pan_encoder,
                             const EncoderModel& tilt_encoder) {
  return {reading_interval(angles.pan, pan_encoder), reading_interval(angles.tilt, tilt_encoder)};
}

}  // namespace omni
