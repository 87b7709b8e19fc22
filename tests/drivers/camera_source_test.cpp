// Camera sources: the simulated camera pairs each image with the stage readings it was rendered
// at; a missing V4L2 device is a DeviceError.
#include <catch2/catch.hpp>

#include "core/common/error.hpp"
#include "drivers/camera/sim_camera_source.hpp"
#include "drivers/camera/v4l2_camera_source.hpp"
#include "drivers/sim/sim_stage.hpp"

using namespace omni::drivers;
using namespace std::chrono_literals;

TEST_CASE("the simulated camera renders at the stage's readings, stamped at them", "[camera]") {
  auto clock = std::make_shared<ManualClock>();
  SimStage stage({}, clock);
  std::vector<AngleReading> seen;
  SimCameraSource camera(
      stage,
      [&](const AngleReading& a, vpImage<unsigned char>& image) {
        seen.push_back(a);
        image = static_cast<unsigned char>(100 + 100 * a.pan_rad);
      },
      64, 48);
  stage.move_to(0.5, 0.1, clock->now() + 10s);
  const auto frame = camera.grab(clock->now() + 1s);
  REQUIRE(frame);
  REQUIRE(frame->angles);
  REQUIRE(seen.size() == 1);
  CHECK(frame->angles->pan_rad == seen[0].pan_rad);
  CHECK(frame->stamp == clock->now());
  CHECK(frame->image.getWidth() == 64);
  CHECK(frame->image.getHeight() == 48);
  CHECK(frame->image[10][10] == static_cast<unsigned char>(100 + 100 * seen[0].pan_rad));
  CHECK(frame->index == 0);
  CHECK(camera.grab(clock->now() + 1s)->index == 1);
  CHECK_THROWS_AS(SimCameraSource(stage, nullptr, 64, 48), omni::InvalidArgument);
}

TEST_CASE("a V4L2 camera that is not there is a DeviceError", "[camera]") {
  CHECK_THROWS_AS(V4l2CameraSource("/dev/video-not-here"), omni::DeviceError);
}
