// The simulated stage on a manual clock: trapezoidal motion, limits, noise, faults.
#include <catch2/catch.hpp>
#include <cmath>

#include "core/common/error.hpp"
#include "drivers/sim/sim_stage.hpp"
#include "tests/drivers/stage_options.hpp"

using namespace omni::drivers;
using namespace std::chrono_literals;

namespace {

double seconds(SteadyClock::duration d) { return std::chrono::duration<double>(d).count(); }

}  // namespace

TEST_CASE("a move follows the trapezoidal profile and takes the time it predicts", "[sim]") {
  auto clock = std::make_shared<ManualClock>();
  SimStageOptions o = testing::stage_options(false);
  SimStage stage(o, clock);
  const double v = o.pan.speed_rad_s, a = o.pan.accel_rad_s2;
  const double distance = 1.2;  // long enough to reach full speed: v²/a = 0.1225 rad
  const TimePoint t0 = clock->now();
  stage.start_move_to(distance, 0.0, t0 + 10s);
  double peak_speed = 0, prev_x = 0, prev_v = 0, peak_accel = 0;
  const double dt = 0.001;
  while (stage.moving(Axis::kPan)) {
    clock->advance(1ms);
    const double x = stage.exact_readings().pan_rad;
    const double vel = (x - prev_x) / dt;
    peak_speed = std::max(peak_speed, std::abs(vel));
    if (stage.moving(Axis::kPan)) peak_accel = std::max(peak_accel, std::abs(vel - prev_v) / dt);
    prev_x = x;
    prev_v = vel;
    REQUIRE(seconds(clock->now() - t0) < 10);
  }
  // Trapezoid: T = D/v + v/a; the integrator works in 1 ms steps and snaps on arrival.
  const double expected_s = distance / v + v / a;
  CHECK(seconds(clock->now() - t0) == Approx(expected_s).margin(0.005));
  CHECK(peak_speed <= v * (1 + 1e-9));
  CHECK(peak_speed >= v * 0.999);
  CHECK(peak_accel <= a * (1 + 1e-6));  // (x_k − x_k−1)/dt changes by at most a·dt per step
  CHECK(peak_accel >= a * 0.99);
  CHECK(stage.exact_readings().pan_rad == Approx(distance).margin(1e-12));
}

TEST_CASE("move_to waits on the stage clock and readings match the truth within the noise",
          "[sim]") {
  auto clock = std::make_shared<ManualClock>();
  SimStageOptions o;  // docs/simulation.md noise: σ = 0.001°, quantum 0.001°
  o.pan.encoder.scale = 1 + 5e-5;
  o.pan.encoder.amplitude_rad = {0.008 * M_PI / 180, 0.003 * M_PI / 180};
  o.pan.encoder.phase_rad = {0.3, 1.1};
  SimStage stage(o, clock);
  stage.move_to(0.5, -0.25, clock->now() + 10s);
  const AngleReading exact = stage.exact_readings();
  const AngleReading truth = stage.true_angles();
  CHECK(exact.pan_rad == Approx(0.5).margin(1e-12));
  CHECK(exact.tilt_rad == Approx(-0.25).margin(1e-12));
  CHECK(truth.pan_rad == Approx(o.pan.encoder.true_from_reading(0.5)).margin(1e-15));
  CHECK(std::abs(truth.pan_rad - 0.5) > 1e-6);  // the encoder model is really applied
  const AngleReading r = stage.angles(clock->now());
  CHECK(r.stamp == clock->now());
  const double bound = 0.5 * o.pan.quantum_rad + 5 * o.pan.noise_sigma_rad;
  CHECK(std::abs(r.pan_rad - 0.5) <= bound);
  CHECK(std::abs(r.tilt_rad + 0.25) <= bound);
  // Readings are whole multiples of the quantum.
  CHECK(std::abs(r.pan_rad / o.pan.quantum_rad - std::round(r.pan_rad / o.pan.quantum_rad)) < 1e-6);
}

TEST_CASE("reading noise has the configured spread", "[sim]") {
  auto clock = std::make_shared<ManualClock>();
  SimStageOptions o;
  o.pan.quantum_rad = 1e-9;  // isolate the noise
  SimStage stage(o, clock);
  const int n = 4000;
  double sum = 0, sum2 = 0;
  for (int i = 0; i < n; ++i) {
    const double x = stage.angles(clock->now()).pan_rad;
    sum += x;
    sum2 += x * x;
  }
  const double mean = sum / n;
  const double sd = std::sqrt(sum2 / n - mean * mean);
  const double sigma = o.pan.noise_sigma_rad;
  CHECK(std::abs(mean) < 5 * sigma / std::sqrt(n));
  CHECK(std::abs(sd / sigma - 1) < 5 / std::sqrt(2.0 * n));  // 5 standard errors of an s.d.
}

TEST_CASE("limits are refused before anything moves", "[sim][limits]") {
  auto clock = std::make_shared<ManualClock>();
  SimStage stage(testing::stage_options(false), clock);
  CHECK_THROWS_AS(stage.move_to(0.0, 2.0, clock->now() + 1s), omni::InvalidArgument);
  CHECK_THROWS_AS(stage.move_to(NAN, 0.0, clock->now() + 1s), omni::InvalidArgument);
  stage.set_user_limits(Axis::kPan, {-0.5, 0.5});
  CHECK_THROWS_AS(stage.move_to(0.6, 0.0, clock->now() + 1s), omni::InvalidArgument);
  CHECK_FALSE(stage.moving(Axis::kPan));
  CHECK(stage.exact_readings().pan_rad == 0.0);
  CHECK_NOTHROW(stage.move_to(0.4, 0.0, clock->now() + 5s));
  CHECK_THROWS_AS(stage.set_user_limits(Axis::kPan, {1.0, -1.0}), omni::InvalidArgument);
  CHECK_THROWS_AS(stage.set_speed(Axis::kPan, 100.0, clock->now()), omni::InvalidArgument);
}

TEST_CASE("velocity mode runs at the signed rate and stops at the travel limit", "[sim]") {
  auto clock = std::make_shared<ManualClock>();
  SimStage stage(testing::stage_options(false), clock);
  stage.set_velocity(-0.2, 0.1, clock->now());
  clock->advance(2s);
  CHECK(stage.velocity(Axis::kPan) == Approx(-0.2));
  CHECK(stage.velocity(Axis::kTilt) == Approx(0.1));
  // Runs into the tilt limit (π/2) after about 16 s.
  clock->advance(20s);
  CHECK(stage.at_limit(Axis::kTilt));
  CHECK(stage.exact_readings().tilt_rad == Approx(M_PI / 2));
  stage.stop(clock->now());
  stage.wait_until_stopped(clock->now() + 2s);
  CHECK_FALSE(stage.moving(Axis::kPan));
  CHECK_THROWS_AS(stage.set_velocity(5.0, 0.0, clock->now()), omni::InvalidArgument);
}

TEST_CASE("a stuck axis times out exactly at the deadline", "[sim][faults]") {
  auto clock = std::make_shared<ManualClock>();
  SimStage stage(testing::stage_options(false), clock);
  stage.set_stuck(Axis::kTilt, true);
  const TimePoint deadline = clock->now() + 3s;
  CHECK_THROWS_AS(stage.move_to(0.1, 0.1, deadline), omni::TimeoutError);
  CHECK(clock->now() == deadline);
  CHECK(stage.exact_readings().tilt_rad == 0.0);
  stage.set_stuck(Axis::kTilt, false);
  CHECK_NOTHROW(stage.wait_until_stopped(clock->now() + 3s));
  CHECK(stage.exact_readings().tilt_rad == Approx(0.1));
}

TEST_CASE("halt stops dead, home returns to zero, options are checked", "[sim]") {
  auto clock = std::make_shared<ManualClock>();
  SimStage stage(testing::stage_options(false), clock);
  stage.start_move_to(1.0, 0.0, clock->now());
  clock->advance(500ms);
  stage.halt(clock->now());
  const double at = stage.exact_readings().pan_rad;
  clock->advance(1s);
  CHECK(stage.exact_readings().pan_rad == at);
  stage.home(clock->now() + 10s);
  CHECK(stage.exact_readings().pan_rad == 0.0);
  SimStageOptions bad;
  bad.pan.max_speed_rad_s = -1;
  CHECK_THROWS_AS(SimStage(bad), omni::InvalidArgument);
}
