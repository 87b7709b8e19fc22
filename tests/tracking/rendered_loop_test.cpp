// The closed loop on rendered images of the reference rig: the renderer draws the target at the
// stage's true pose, the vision tracks it on pixels, the loop servos the stage. Judged against the
// truth (the target's true reference point at exposure), never against the estimator itself.
#include <catch2/catch.hpp>
#include <cstdlib>
#include <string>

#include "core/sim/rig.hpp"
#include "plugin/tracking/rendered_simulation.hpp"
#include "plugin/tracking/track_run.hpp"
#include "tests/support/test_files.hpp"

using namespace omni;
using namespace omni::tracking;

namespace {
using test::share_path;
}  // namespace

TEST_CASE(
    "rendered loop: the rail at 100 mm/s is followed and measured with the session's "
    "calibration",
    "[tracking][rendered]") {
  // run_track: the session's rig is the truth, its calibration (estimated from rendered images
  // by the inside-out bundle) what the loop runs and measures with.
  TrackRequest r;
  r.session_path = share_path("sessions/sim-paper-2024.json");
  r.trajectory_path = share_path("trajectories/t2-rail-100mms.json");
  r.duration_s = 2.5;
  const auto res = run_track(r);
  const TrackingSummary& s = res.summary;
  CHECK(s.mode == "rendered");
  CHECK(s.calibration == "paper-2024-calibration.json");
  CHECK(s.frames == 75);
  CHECK(s.lock_lost_frames == 0);
  CHECK(s.measured_points == 75);
  CHECK(s.mean_abs_err_mm <= 0.3);  // the goal
  CHECK(s.max_pixel_error_settled_px < 2.0);
  CHECK(s.limit_hits == 0);
  // Every measured frame carries Σ_p from the vision's pose covariance, the readings, the
  // calibration and the timing term; the errors against the truth are consistent with it.
  CHECK(s.covariance_points == 75);
  CHECK(s.coverage95 >= 0.8);
  CHECK(s.nees_mean > 0.5);
  CHECK(s.nees_mean < 6.0);
  CHECK(s.mean_sigma_mm > 0.01);
  CHECK(s.mean_sigma_mm < 0.3);
  for (const FrameRecord& f : res.records) {
    REQUIRE(f.point.has_value());
    CHECK(f.point->ok());
    CHECK(f.point->dots_used > 0);
  }
}

TEST_CASE("rendered loop: a jump is lost, searched and re-acquired", "[tracking][rendered]") {
  const sim::Rig rig = sim::load_rig(share_path("rigs/paper-2024.json"));
  PointSimulationOptions o = options_from_rig(rig);
  o.duration_s = 6.5;
  const auto res =
      run_rendered_simulation(Trajectory::load(share_path("trajectories/jump.json")), rig, o);
  const TrackingSummary& s = res.summary;
  CHECK(s.reacquisitions == 1);
  CHECK(s.max_reacquire_s < 3.0);
  CHECK(res.records.back().result.state == servo::LockState::kTracking);
  CHECK(res.records.back().abs_err_m < 0.3e-3);
  CHECK(s.limit_hits == 0);
}
