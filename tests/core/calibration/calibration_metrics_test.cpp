#include <catch2/catch.hpp>
#include <cmath>

#include "core/calibration/calibration_metrics.hpp"

TEST_CASE("axis errors: known offsets give known figures") {
  const omni::AxisLine truth = omni::AxisLine::make({0, -1, 0}, {-0.04, 0, -0.03});
  const omni::AxisErrors same = omni::axis_errors(truth, truth);
  CHECK(same.direction_err_deg == Approx(0).margin(1e-9));
  CHECK(same.position_err_mm == Approx(0).margin(1e-9));
  CHECK(same.transfer_err_mm == Approx(0).margin(1e-9));
  // a parallel line 1 mm away: direction 0, position 1 mm, transfer |(I − R(30°))·d| = 2 sin 15°
  const omni::AxisLine shifted = omni::AxisLine::make({0, -1, 0}, {-0.039, 0, -0.03});
  const omni::AxisErrors s = omni::axis_errors(shifted, truth);
  CHECK(s.direction_err_deg == Approx(0).margin(1e-9));
  CHECK(s.position_err_mm == Approx(1.0).epsilon(1e-9));
  CHECK(s.transfer_err_mm == Approx(2 * std::sin(M_PI / 12)).epsilon(1e-9));
  // a line tilted 0.1° about the true point
  const double t = 0.1 * M_PI / 180;
  const omni::AxisLine tilted =
      omni::AxisLine::make({std::sin(t), -std::cos(t), 0}, {-0.04, 0, -0.03});
  CHECK(omni::axis_errors(tilted, truth).direction_err_deg == Approx(0.1).epsilon(1e-6));
}

TEST_CASE("encoder model error is the largest curve difference") {
  omni::EncoderModel truth, est;
  truth.amplitude_rad = {0.008 * M_PI / 180, 0.0};
  // a·sin(r) with zero phase: the largest difference is a
  CHECK(omni::encoder_model_err_deg(est, truth) == Approx(0.008).epsilon(0.01));
  CHECK(omni::encoder_model_err_deg(truth, truth) == Approx(0).margin(1e-12));
}
