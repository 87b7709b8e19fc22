#include "plugin/tracking/track_run.hpp"

#include <cmath>
#include <filesystem>
#include <optional>

#include "core/common/error.hpp"
#include "core/io/json_file.hpp"
#include "plugin/tracking/rendered_simulation.hpp"

namespace omni::tracking {

namespace {
constexpr double kDeg = 3.14159265358979323846 / 180.0;
}

void TrackRequest::Check() const {
  if (!std::isfinite(duration_s) || duration_s < 0.0) {
    throw InvalidArgument("track: --duration must be >= 0 s, got " + std::to_string(duration_s));
  }
  if (!(frame_rate_hz > 0.0) || !std::isfinite(frame_rate_hz)) {
    throw InvalidArgument("track: frame rate must be > 0");
  }
  if (!std::isfinite(start_pan_offset_deg + start_tilt_offset_deg + true_time_offset_ms +
                     assumed_time_offset_ms)) {
    throw InvalidArgument("track: offsets must be finite");
  }
}

PointSimulationOptions default_point_simulation() {
  PointSimulationOptions o;
  o.truth = reference_stage_model();
  o.calibrated = o.truth;
  o.stage.limits.pan_min = -370 * kDeg;
  o.stage.limits.pan_max = 370 * kDeg;
  o.stage.limits.tilt_min = -60 * kDeg;
  o.stage.limits.tilt_max = 60 * kDeg;
  o.stage.max_rate_rad_s = 1.0;
  o.stage.max_accel_rad_s2 = 4.0;
  o.tracking.servo.max_pan_rate_rad_s = 1.0;
  o.tracking.servo.max_tilt_rate_rad_s = 1.0;
  o.tracking.goal_px = Eigen::Vector2d(o.intrinsics.u0, o.intrinsics.v0);
  return o;
}

PointSimulationResult run_track(const TrackRequest& r) {
  r.Check();
  const io::JsonFile session = io::JsonFile::load(r.session_path, "omnimeter.session", 1);
  const std::string camera =
      session.has(session.root(), "camera") ? session.string(session.root(), "camera") : "";
  const std::string instrument =
      session.has(session.root(), "instrument") ? session.string(session.root(), "instrument") : "";
  if (camera != "sim" && instrument != "fake") {
    throw DeviceError("track: session " + r.session_path + " uses camera \"" + camera +
                      "\"; the tracking loop drives only simulated sessions in this build");
  }
  const Trajectory trajectory =
      r.trajectory_path.empty() ? Trajectory::stationary(Eigen::Vector3d(0.0, 0.1, 2.0),
                                                         r.duration_s > 0.0 ? r.duration_s : 10.0)
                                : Trajectory::load(r.trajectory_path);
  std::string rig_path;
  if (session.has(session.root(), "rig")) {
    rig_path = session.string(session.root(), "rig");
    if (!rig_path.empty() && rig_path.front() != '/') {
      rig_path = std::filesystem::path(r.session_path).parent_path().append(rig_path).string();
    }
  }
  const std::string mode = r.mode.empty() ? (rig_path.empty() ? "point" : "rendered") : r.mode;
  if (mode != "point" && mode != "rendered") {
    throw InvalidArgument("track: mode must be \"point\" or \"rendered\", got \"" + mode + "\"");
  }
  if (mode == "rendered" && rig_path.empty()) {
    session.fail("rig", "the rendered loop needs the session to name a rig file");
  }
  std::optional<sim::Rig> rig;
  if (!rig_path.empty()) rig = sim::load_rig(rig_path);
  PointSimulationOptions o = rig ? options_from_rig(*rig) : default_point_simulation();
  o.duration_s = r.duration_s;
  o.seed = r.seed;
  o.stage.seed = r.seed;
  o.frame_rate_hz = r.frame_rate_hz;
  o.start_pan_offset_rad = r.start_pan_offset_deg * kDeg;
  o.start_tilt_offset_rad = r.start_tilt_offset_deg * kDeg;
  o.true_time_offset_s = r.true_time_offset_ms * 1e-3;
  o.tracking.angles.time_offset_s = r.assumed_time_offset_ms * 1e-3;
  if (mode == "rendered") return run_rendered_simulation(trajectory, *rig, o);
  return run_point_simulation(trajectory, o);
}

}  // namespace omni::tracking
