// AngleInterval / AngleLimits: unlimited by default, closed intervals, check() as the stage's user
// limits have always been checked; and StampedReadings::at puts each value in its field.
#include <catch2/catch.hpp>

#include <cmath>
#include <type_traits>

#include "core/common/error.hpp"
#include "core/kinematics/angle_limits.hpp"
#include "core/kinematics/angle_reading.hpp"
#include "core/kinematics/encoder_model.hpp"

using namespace omni;

TEST_CASE("angle interval: closed, unlimited by default, checked") {
  const ReadingInterval unlimited;
  CHECK(unlimited.contains(1e8));
  CHECK(unlimited.contains(-1e8));
  const ReadingInterval i{-0.5, 0.25};
  CHECK(i.contains(-0.5));
  CHECK(i.contains(0.25));
  CHECK_FALSE(i.contains(0.2500001));
  CHECK_FALSE(i.contains(std::nan("")));
  CHECK(i.clamp(1.0) == 0.25);
  CHECK(i.clamp(-1.0) == -0.5);
  CHECK(i.clamp(0.1) == 0.1);
  CHECK_NOTHROW(i.check("pan"));
  CHECK_NOTHROW(ReadingInterval{0.1, 0.1}.check("pan"));  // a single angle holds the axis
  CHECK_THROWS_AS((ReadingInterval{0.2, 0.1}.check("pan")), InvalidArgument);
  CHECK_THROWS_AS((ReadingInterval{0.0, INFINITY}.check("pan")), InvalidArgument);
  CHECK_THROWS_AS((ReadingInterval{std::nan(""), 1.0}.check("pan")), InvalidArgument);
}

TEST_CASE("angle limits: both axes, readings and true angles are different types") {
  TrueAngleLimits t;
  t.pan = {-1.0, 1.0};
  t.tilt = {-0.5, 0.5};
  CHECK(t.contains(0.9, -0.4));
  CHECK_FALSE(t.contains(1.1, 0.0));
  CHECK_FALSE(t.contains(0.0, 0.6));
  static_assert(!std::is_same<ReadingLimits, TrueAngleLimits>::value, "distinct types");
  static_assert(!std::is_convertible<ReadingLimits, TrueAngleLimits>::value, "no silent mix");
  const ReadingLimits r = same_numbers_as<EncoderReadingsTag>(t);
  CHECK(r.pan.min_rad == -1.0);
  CHECK(r.pan.max_rad == 1.0);
  CHECK(r.tilt.min_rad == -0.5);
  CHECK(r.tilt.max_rad == 0.5);
}

TEST_CASE("stamped readings: at() names the stamp first whatever the fields' order") {
  const StampedReadings r = StampedReadings::at(12.5, 0.1, -0.2);
  CHECK(r.stamp == 12.5);
  CHECK(r.pan_rad == 0.1);
  CHECK(r.tilt_rad == -0.2);
}

TEST_CASE("limits through an encoder model: the ends map both ways, unlimited stays unlimited") {
  EncoderModel pan;
  pan.scale = 1.0 + 2e-4;
  pan.amplitude_rad = {3e-4, 1e-4};  // 0.017 deg and 0.006 deg
  pan.phase_rad = {0.7, -1.9};
  EncoderModel tilt;
  tilt.scale = 1.0 - 1.5e-4;
  tilt.amplitude_rad = {-2e-4, 5e-5};
  tilt.phase_rad = {2.1, 0.3};

  ReadingLimits readings;
  readings.pan = {-2.5, 3.0};
  readings.tilt = {-0.8, 1.2};
  const TrueAngleLimits angles = true_limits(readings, pan, tilt);
  CHECK(angles.pan.min_rad == pan.true_from_reading(-2.5));
  CHECK(angles.pan.max_rad == pan.true_from_reading(3.0));
  CHECK(angles.tilt.min_rad == tilt.true_from_reading(-0.8));
  CHECK(angles.tilt.max_rad == tilt.true_from_reading(1.2));
  // The model moves the ends by its scale and harmonics: the numbers are not the same.
  CHECK(std::abs(angles.pan.max_rad - 3.0) > 1e-4);

  // And back: the readings again, to the Newton inverse's precision.
  const ReadingLimits back = reading_limits(angles, pan, tilt);
  CHECK(back.pan.min_rad == Approx(-2.5).margin(1e-12));
  CHECK(back.pan.max_rad == Approx(3.0).margin(1e-12));
  CHECK(back.tilt.min_rad == Approx(-0.8).margin(1e-12));
  CHECK(back.tilt.max_rad == Approx(1.2).margin(1e-12));

  // Every reading inside the reading limits is a true angle inside the true limits (monotonic).
  for (int i = 0; i <= 1000; ++i) {
    const double r = -2.5 + 5.5 * i / 1000.0;
    CHECK(angles.pan.contains(pan.true_from_reading(r)));
  }

  // A stage without limits stays without them.
  const TrueAngleLimits open = true_limits(ReadingLimits{}, pan, tilt);
  CHECK(open.pan.min_rad == -ReadingInterval::kUnlimitedRad);
  CHECK(open.pan.max_rad == ReadingInterval::kUnlimitedRad);
  const ReadingLimits open_back = reading_limits(TrueAngleLimits{}, pan, tilt);
  CHECK(open_back.tilt.max_rad == TrueAngleInterval::kUnlimitedRad);
  CHECK(open_back.tilt.min_rad == -TrueAngleInterval::kUnlimitedRad);
}
