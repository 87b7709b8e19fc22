// The live tracker's failure paths on devices: a camera that fails mid-run, a frame of the wrong
// size, a recording that ends. (Tracking on rendered images in real time is in
// tests/plugin/session/tracking_session_test.cpp.)
#include <catch2/catch.hpp>
#include <chrono>
#include <thread>

#include "core/common/error.hpp"
#include "core/sim/rig.hpp"
#include "drivers/sim/sim_stage.hpp"
#include "plugin/tracking/live_tracker.hpp"

using namespace omni;
using namespace std::chrono_literals;

namespace {

// Blank frames of a given size; throws DeviceError on grab number `fail_at` (0: never); ends
// (nullopt) after `frames` grabs (0: never).
class FakeCamera : public drivers::CameraSource {
 public:
  FakeCamera(unsigned w, unsigned h, int fail_at, int frames)
      : w_(w), h_(h), fail_at_(fail_at), frames_(frames) {}
  std::optional<drivers::CameraFrame> grab(drivers::Deadline) override {
    ++grabs_;
    if (fail_at_ > 0 && grabs_ == fail_at_) throw DeviceError("fake camera: unplugged");
    if (frames_ > 0 && grabs_ > frames_) return std::nullopt;
    std::this_thread::sleep_for(5ms);
    drivers::CameraFrame f;
    f.image.resize(h_, w_, 128);
    f.stamp = drivers::SteadyClock::now();
    f.index = static_cast<std::uint64_t>(grabs_);
    return f;
  }
  std::string describe() const override { return "fake camera"; }
  int grabs() const { return grabs_; }

 private:
  unsigned w_, h_;
  int fail_at_, frames_;
  int grabs_ = 0;
};

struct Parts {
  sim::Rig rig;
  Calibration cal;
  drivers::SimStage stage;
  explicit Parts(const sim::Rig& r)
      : rig(r), stage(drivers::SimStageOptions{}.with_model(r.stage)) {
    cal.model = r.stage;
    cal.pan_repeatability_rad = cal.tilt_repeatability_rad = 1e-5;
  }
};

sim::Rig reference_rig() {
  const char* share = std::getenv("OMNI_SHARE_DIR");
  REQUIRE(share != nullptr);
  return sim::load_rig(std::string(share) + "/rigs/paper-2024.json");
}

}  // namespace

TEST_CASE("live tracker: a camera failing mid-run ends it, halts the stage, stop() reports it",
          "[tracking][live]") {
  Parts p(reference_rig());
  FakeCamera camera(p.rig.main.width_px, p.rig.main.height_px, 4, 0);
  tracking::LiveTracker tracker(p.stage, camera, p.rig.main.intrinsics, p.cal, p.rig.target);
  int points = 0;
  tracker.start([&](const MeasuredPoint&) { ++points; });
  const auto t0 = std::chrono::steady_clock::now();
  while (tracker.stats().error.empty() && std::chrono::steady_clock::now() - t0 < 10s) {
    std::this_thread::sleep_for(10ms);
  }
  CHECK_THAT(tracker.stats().error, Catch::Contains("unplugged"));
  CHECK(tracker.stats().frames == 3);
  CHECK(points == 0);  // blank frames: nothing seen, nothing measured
  try {
    tracker.stop();
    FAIL("stop() did not report the camera's error");
  } catch (const DeviceError& e) {
    CHECK_THAT(e.what(), Catch::Contains("unplugged"));
  }
  const drivers::StageStatus st = p.stage.status(drivers::deadline_in(1s));
  CHECK_FALSE(st.pan.moving);
  CHECK_FALSE(st.tilt.moving);
  CHECK_NOTHROW(tracker.stop());  // the error is reported once
}

TEST_CASE("live tracker: a frame of another size than the camera model is refused",
          "[tracking][live]") {
  Parts p(reference_rig());
  FakeCamera camera(640, 480, 0, 0);
  tracking::LiveTrackerOptions o;
  o.width_px = p.rig.main.width_px;
  o.height_px = p.rig.main.height_px;
  tracking::LiveTracker tracker(p.stage, camera, p.rig.main.intrinsics, p.cal, p.rig.target, o);
  try {
    tracker.step();
    FAIL("a 640x480 frame was accepted");
  } catch (const FormatError& e) {
    CHECK_THAT(e.what(), Catch::Contains("640x480") && Catch::Contains("2592x1944"));
  }
}

TEST_CASE("live tracker: a finite source ends the run without an error", "[tracking][live]") {
  Parts p(reference_rig());
  FakeCamera camera(p.rig.main.width_px, p.rig.main.height_px, 0, 3);
  tracking::LiveTracker tracker(p.stage, camera, p.rig.main.intrinsics, p.cal, p.rig.target);
  for (int i = 0; i < 3; ++i) {
    const auto f = tracker.step();
    REQUIRE(f.has_value());
    CHECK_FALSE(f->result.measured);
    CHECK(f->point.status == MeasureStatus::kNotVisible);
  }
  CHECK_FALSE(tracker.step().has_value());
  CHECK(tracker.stats().frames == 3);
  // Bad options are refused before anything moves.
  tracking::LiveTrackerOptions bad;
  bad.time_sigma_s = -1.0;
  CHECK_THROWS_AS(
      tracking::LiveTracker(p.stage, camera, p.rig.main.intrinsics, p.cal, p.rig.target, bad),
      InvalidArgument);
}
