// The project's one type for an axis's angle limits (docs/conventions.md "Angle limits").
//
// A stage has limits twice over: on its ENCODER READINGS (what the device is commanded in and
// reports; hardware travel, user limits, the tracking loop's limits) and on the TRUE angles of the
// two-axis model (a simulated rig's travel, aiming with TwoAxisModel::aim). The calibrated
// EncoderModel maps one to the other, so the same numbers mean different things. The interval is
// therefore one template over what it bounds, and the two instances are different types:
//
//   ReadingInterval   / ReadingLimits    bound encoder readings [rad];
//   TrueAngleInterval / TrueAngleLimits  bound true angles [rad].
//
// A value of one is not a value of the other; turning one into the other goes through an
// encoder model (or, where a simulation takes the numbers as they are, an explicit
// `same_numbers_as<To>` that says so).
#pragma once

namespace omni {

/// Throws InvalidArgument naming `what` unless [min_rad, max_rad] is a finite interval
/// (AngleInterval::check).
void check_angle_interval(double min_rad, double max_rad, const char* what);

/// What an AngleInterval bounds: encoder readings, or true angles.
struct EncoderReadingsTag {};
struct TrueAnglesTag {};

/// A closed interval [min_rad, max_rad] of one axis's angles [rad]; the default is unlimited.
template <class Of>
struct AngleInterval {
  static constexpr double kUnlimitedRad = 1e9;
  double min_rad = -kUnlimitedRad;
  double max_rad = kUnlimitedRad;

  bool contains(double angle_rad) const { return angle_rad >= min_rad && angle_rad <= max_rad; }
  /// `angle_rad` moved into the interval.
  double clamp(double angle_rad) const {
    return angle_rad < min_rad ? min_rad : (angle_rad > max_rad ? max_rad : angle_rad);
  }
  /// Throws InvalidArgument naming `what` unless both ends are finite and min_rad <= max_rad (a
  /// single angle is an interval: it holds an axis still).
  void check(const char* what) const { check_angle_interval(min_rad, max_rad, what); }
};

/// The limits of both axes; the default is unlimited.
template <class Of>
struct AngleLimits {
  AngleInterval<Of> pan, tilt;
  bool contains(double pan_rad, double tilt_rad) const {
    return pan.contains(pan_rad) && tilt.contains(tilt_rad);
  }
};

using ReadingInterval = AngleInterval<EncoderReadingsTag>;
using TrueAngleInterval = AngleInterval<TrueAnglesTag>;
/// Limits of the pan and tilt encoder readings [rad].
using ReadingLimits = AngleLimits<EncoderReadingsTag>;
/// Limits of the pan and tilt true angles [rad].
using TrueAngleLimits = AngleLimits<TrueAnglesTag>;

struct EncoderModel;

/// An interval's ends carried through an axis's encoder model: reading -> true angle, and true
/// angle -> reading (EncoderModel::true_from_reading / reading_from_true). An end beyond
/// kUnlimitedEndRad (about 160 000 turns) means "unlimited" and stays as it is, so a stage without
/// limits stays without them whatever the model's scale.
constexpr double kUnlimitedEndRad = 1e6;
TrueAngleInterval true_interval(const ReadingInterval& readings, const EncoderModel& encoder);
ReadingInterval reading_interval(const TrueAngleInterval& angles, const EncoderModel& encoder);
/// Both axes: pan through `pan_encoder`, tilt through `tilt_encoder`.
TrueAngleLimits true_limits(const ReadingLimits& readings, const EncoderModel& pan_encoder,
                            const EncoderModel& tilt_encoder);
ReadingLimits reading_limits(const TrueAngleLimits& angles, const EncoderModel& pan_encoder,
                             const EncoderModel& tilt_encoder);

/// The same numbers taken as the other kind of limits, without an encoder model: only where the
/// caller states why that is right (e.g. a simulation whose encoders are ideal near zero).
template <class To, class From>
AngleLimits<To> same_numbers_as(const AngleLimits<From>& limits) {
  AngleLimits<To> out;
  out.pan.min_rad = limits.pan.min_rad;
  out.pan.max_rad = limits.pan.max_rad;
  out.tilt.min_rad = limits.tilt.min_rad;
  out.tilt.max_rad = limits.tilt.max_rad;
  return out;
}

}  // namespace omni
