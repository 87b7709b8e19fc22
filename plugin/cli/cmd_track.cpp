// `omnimeter track`: follow a moving target with the stage and stream measured points
// (docs/tracking.md). A thin adapter over omni::tracking::run_track.
#include <fmt/core.h>

#include <string>

#include "core/io/atomic_file.hpp"
#include "plugin/cli/command.hpp"
#include "plugin/tracking/track_run.hpp"

namespace {

omni::cli::RunFn setup(CLI::App& app) {
  auto req = std::make_shared<omni::tracking::TrackRequest>();
  auto out_csv = std::make_shared<std::string>();
  auto out_json = std::make_shared<std::string>();
  app.add_option("--session", req->session_path, "Session configuration (omnimeter.session)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--trajectory", req->trajectory_path,
                 "Target trajectory (omnimeter.trajectory, e.g. share/trajectories/jump.json); "
                 "default: a target resting 2 m ahead")
      ->check(CLI::ExistingFile);
  app.add_option("--duration", req->duration_s, "Seconds to run (default: the trajectory's)");
  app.add_option("--out", *out_csv, "Per-frame points as CSV (mm, deg)");
  app.add_option("--json", *out_json, "Summary as JSON (frames, rate_hz, lock_lost_frames, ...)");
  app.add_option("--seed", req->seed, "Random seed of the simulation");
  app.add_option("--mode", req->mode,
                 "Simulation: rendered (images + vision) or point (no images); default: rendered "
                 "when the session names a rig")
      ->check(CLI::IsMember({"rendered", "point"}));
  app.add_option("--fps", req->frame_rate_hz, "Camera frame rate [Hz]");
  app.add_option("--start-offset-deg", req->start_pan_offset_deg,
                 "Start this many degrees of pan off the target");
  app.add_option("--start-tilt-offset-deg", req->start_tilt_offset_deg,
                 "Start this many degrees of tilt off the target");
  app.add_option("--sim-time-offset-ms", req->true_time_offset_ms,
                 "Simulated camera-to-stage clock offset [ms]");
  app.add_option(
      "--time-offset-ms", req->assumed_time_offset_ms,
      "Camera-to-stage clock offset the loop applies [ms] (t_stage = t_camera + offset)");
  return [req, out_csv, out_json]() {
    const omni::tracking::PointSimulationResult res = omni::tracking::run_track(*req);
    const nlohmann::json j = omni::tracking::to_json(res.summary);
    if (!out_csv->empty()) omni::tracking::write_points_csv(*out_csv, res.records);
    if (!out_json->empty()) omni::io::write_file_atomic(*out_json, j.dump(2) + "\n");
    const auto& s = res.summary;
    fmt::print(
        "track ({}): {} frames, loop {:.0f} Hz ({:.0f} Hz while tracking), lock lost {} frames, {} "
        "re-acquisitions "
        "(longest {:.2f} s), error mean {:.4f} mm max {:.4f} mm, max pixel error {:.2f} px ({:.2f} "
        "px "
        "after {:.1f} s of lock), limit hits {}\n",
        s.mode, s.frames, s.rate_hz, s.tracking_rate_hz, s.lock_lost_frames, s.reacquisitions,
        s.max_reacquire_s, s.mean_abs_err_mm, s.max_abs_err_mm, s.max_pixel_error_px,
        s.max_pixel_error_settled_px, s.settle_s, s.limit_hits);
    return 0;
  };
}

const omni::cli::Registrar reg{"track", "Follow a moving target with the stage; stream points",
                               setup};

}  // namespace
