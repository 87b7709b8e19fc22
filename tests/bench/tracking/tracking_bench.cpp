// Tracking benchmark: the rendered closed loop's own cost per frame (vision + control; rendering
// and the stage simulation excluded) on the reference rig "paper-2024" with the session's
// calibration, over the first N frames of the T2 rail (100 mm/s; frame-to-frame dot tracking) and
// of the 360° walk (10°/s; the stage turns 0.76 dot pitch per frame, so every frame is a cold
// detection). Times are this thread's CPU time (one core); the *_wall_* keys give wall time.
// Prints JSON (stable keys) and writes it to --out FILE. Never asserts.
//
//   bench_tracking [--out FILE] [--frames N] [--seed S]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/calibration/calibration_file.hpp"
#include "core/sim/rig.hpp"
#include "plugin/tracking/rendered_simulation.hpp"
#include "tests/bench/bench_main.hpp"

using namespace omni;
using namespace omni::tracking;

namespace {

constexpr double kGoalHz = 30.0;

double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct RunCost {
  int frames = 0;
  double cpu_s = 0, wall_s = 0, vision_cpu_s = 0, control_cpu_s = 0;
  std::vector<double> frame_cpu_ms;
  int lock_lost_frames = 0;
  double mean_abs_err_mm = 0;
};

RunCost run(const std::string& trajectory_path, const sim::Rig& rig, PointSimulationOptions o,
            int frames) {
  // A little more than N frame intervals: frame k is exposed at k / fps, k = 1..floor(d·fps).
  o.duration_s = (frames + 0.5) / o.frame_rate_hz;
  const PointSimulationResult res =
      run_rendered_simulation(Trajectory::load(trajectory_path), rig, o);
  RunCost c;
  c.frames = static_cast<int>(res.records.size());
  for (const FrameRecord& r : res.records) {
    c.vision_cpu_s += r.vision_cpu_s;
    c.control_cpu_s += r.control_cpu_s;
    c.wall_s += r.loop_s;
    c.frame_cpu_ms.push_back((r.vision_cpu_s + r.control_cpu_s) * 1e3);
  }
  c.cpu_s = c.vision_cpu_s + c.control_cpu_s;
  c.lock_lost_frames = res.summary.lock_lost_frames;
  c.mean_abs_err_mm = res.summary.mean_abs_err_mm;
  return c;
}

}  // namespace

int main(int argc, char** argv) {
  const bench::Args args = bench::parse_args("bench_tracking", argc, argv);
  const int frames = static_cast<int>(args.frames.value_or(150));
  const unsigned seed = static_cast<unsigned>(args.seed.value_or(1));
  const char* share_env = std::getenv("OMNI_SHARE_DIR");
  const std::string share = share_env ? share_env : "share";
  try {
    const sim::Rig rig = sim::load_rig(share + "/rigs/paper-2024.json");
    PointSimulationOptions o = options_from_rig(rig);
    o.calibration = read_calibration(share + "/sessions/paper-2024-calibration.json");
    o.calibrated = o.calibration->model;
    o.calibration_name = "paper-2024-calibration.json";
    o.seed = seed;
    o.stage.seed = seed;
    const RunCost rail = run(share + "/trajectories/t2-rail-100mms.json", rig, o, frames);
    const RunCost walk = run(share + "/trajectories/walk-360.json", rig, o, frames);

    auto hz = [](const RunCost& c, double s) { return s > 0.0 ? c.frames / s : 0.0; };
    nlohmann::json j;
    j["frames_rail"] = rail.frames;
    j["frames_walk"] = walk.frames;
    j["track_loop_hz_rail"] = hz(rail, rail.cpu_s);
    j["track_loop_hz_walk"] = hz(walk, walk.cpu_s);
    j["ratio_to_30hz_rail"] = hz(rail, rail.cpu_s) / kGoalHz;
    j["ratio_to_30hz_walk"] = hz(walk, walk.cpu_s) / kGoalHz;
    j["track_loop_ms_rail"] = 1e3 * rail.cpu_s / std::max(rail.frames, 1);
    j["track_loop_ms_walk"] = 1e3 * walk.cpu_s / std::max(walk.frames, 1);
    j["track_loop_median_ms_rail"] = median(rail.frame_cpu_ms);
    j["track_loop_median_ms_walk"] = median(walk.frame_cpu_ms);
    j["vision_ms_per_frame_rail"] = 1e3 * rail.vision_cpu_s / std::max(rail.frames, 1);
    j["vision_ms_per_frame_walk"] = 1e3 * walk.vision_cpu_s / std::max(walk.frames, 1);
    j["control_us_per_frame"] =
        1e6 * (rail.control_cpu_s + walk.control_cpu_s) / std::max(rail.frames + walk.frames, 1);
    j["track_loop_wall_hz_rail"] = hz(rail, rail.wall_s);
    j["track_loop_wall_hz_walk"] = hz(walk, walk.wall_s);
    j["goal_hz"] = kGoalHz;
    j["lock_lost_frames_rail"] = rail.lock_lost_frames;
    j["lock_lost_frames_walk"] = walk.lock_lost_frames;
    j["mean_abs_err_mm_rail"] = rail.mean_abs_err_mm;
    j["mean_abs_err_mm_walk"] = walk.mean_abs_err_mm;
    j["calibration"] = o.calibration_name;
    j["timing"] =
        "thread CPU time of vision + control (tracked_point included) per frame, one core; "
        "rendering and stage simulation excluded; hz = frames / total";
    return bench::emit("bench_tracking", j, args.out_path);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_tracking: %s\n", e.what());
    return 1;
  }
  return 0;
}
