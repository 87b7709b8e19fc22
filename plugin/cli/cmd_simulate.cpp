// `omnimeter simulate --rig FILE --experiment NAME --seed N --out DIR [--step-deg D]`: renders a
// recorded sequence of the simulated rig (docs/simulation.md). Progress goes to stderr when it is
// a terminal; one summary line goes to stdout.
// `omnimeter simulate --random-rig SEED --out rig.json`: draws a random rig (core/sim/random_rig)
// and writes it with its target file beside it, nothing rendered.

#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>

#include "core/common/error.hpp"
#include "core/sim/experiments.hpp"
#include "core/sim/random_rig.hpp"
#include "core/sim/rig.hpp"
#include "core/sim/rig_check.hpp"
#include "plugin/cli/command.hpp"
#include "plugin/cli/progress.hpp"

namespace {

struct SimulateArgs {
  std::string rig;
  std::string experiment;
  uint64_t seed = 0;
  bool seed_given = false;
  std::string out;
  double step_deg = 1.0;
  int threads = 2;
  size_t max_frames = 0;
  std::string image_format = "pgm";
  bool no_truth = false;
  uint64_t random_rig = 0;
  bool random_rig_given = false;
};

int run_random_rig(const SimulateArgs& args) {
  if (!args.rig.empty() || !args.experiment.empty()) {
    throw omni::InvalidArgument(
        "--random-rig writes a rig file: it takes no --rig or --experiment");
  }
  const omni::sim::Rig rig = omni::sim::random_rig(args.random_rig);
  const std::string target = omni::sim::save_rig_with_target(rig, args.out);
  const omni::camera::Intrinsicsd& k = rig.main.intrinsics;
  std::printf(
      "simulate: random rig %s -> %s (target %s)\n  main camera %ux%u, fx %.1f px, kud %.3f; "
      "%zu aux cameras; %zu static targets; target %dx%d, pitch %.0f mm; repeatability pan "
      "%.4f deg, tilt %.4f deg\n",
      rig.name.c_str(), args.out.c_str(), target.c_str(), rig.main.width_px, rig.main.height_px,
      k.px, k.kud, rig.aux.size(), rig.static_targets.size(), rig.target.rows, rig.target.cols,
      rig.target.pitch_m * 1e3, rig.pan_noise.sigma_rad * 180 / M_PI,
      rig.tilt_noise.sigma_rad * 180 / M_PI);
  return 0;
}

int run_simulate(const SimulateArgs& args) {
  if (args.random_rig_given) return run_random_rig(args);
  if (args.experiment.empty()) {
    throw omni::InvalidArgument("simulate: --experiment is required (or --random-rig SEED)");
  }
  const omni::sim::Rig rig =
      args.rig.empty() ? omni::sim::load_default_rig() : omni::sim::load_rig(args.rig);
  // A rig that is not physically sensible still renders, but says so (core/sim/rig_check.hpp).
  for (const std::string& p : omni::sim::check_rig(rig)) {
    std::fprintf(stderr, "simulate: warning: rig %s: %s\n", rig.name.c_str(), p.c_str());
  }
  omni::sim::RunOptions options;
  options.plan.experiment = args.experiment;
  options.plan.seed = args.seed_given ? args.seed : rig.seed;
  options.plan.step_deg = args.step_deg;
  options.out_dir = args.out;
  options.threads = args.threads;
  options.max_frames = args.max_frames;
  options.image_format = args.image_format;
  options.write_truth = !args.no_truth;
  options.progress = omni::cli::frame_progress("rendering");
  const omni::sim::RunSummary s = omni::sim::run_experiment(rig, options);
  std::printf(
      "simulate: %s on rig %s, seed %llu: %zu frames at %zu stage positions in %s (%.1f s)\n",
      args.experiment.c_str(), rig.name.c_str(), static_cast<unsigned long long>(options.plan.seed),
      s.frames, s.steps, s.dir.c_str(), s.seconds);
  return 0;
}

omni::cli::Registrar reg{
    "simulate", "Render a recorded sequence of the simulated rig (calibration runs, T2, R29, V7)",
    [](CLI::App& app) -> omni::cli::RunFn {
      auto args = std::make_shared<SimulateArgs>();
      app.add_option("--rig", args->rig,
                     "Rig file (default: the simulated reference rig share/rigs/paper-2024.json)")
          ->check(CLI::ExistingFile);
      app.add_option("--experiment", args->experiment, "Experiment to render")
          ->check(CLI::IsMember(omni::sim::experiment_names()));
      app.add_option("--random-rig", args->random_rig,
                     "Draw a random rig from this seed and write it to --out (a .json file; its "
                     "target file is written beside it); renders nothing")
          ->each([args](const std::string&) { args->random_rig_given = true; });
      app.add_option("--seed", args->seed, "Random seed (encoder and image noise; default: rig's)")
          ->each([args](const std::string&) { args->seed_given = true; });
      app.add_option("--out", args->out,
                     "Output sequence folder (created); with --random-rig the rig file")
          ->required();
      app.add_option("--step-deg", args->step_deg,
                     "calib-outside sweep step in degrees; must divide 360 (default 1)")
          ->check(CLI::Range(0.01, 90.0));
      app.add_option("--threads", args->threads, "Rendering threads (default 2)")
          ->check(CLI::Range(1, 64));
      app.add_option("--max-frames", args->max_frames, "Render only the first N frames (0: all)");
      app.add_option("--image-format", args->image_format, "pgm (default) or png")
          ->check(CLI::IsMember({"pgm", "png"}));
      app.add_flag("--no-truth", args->no_truth, "Leave the ground truth out of the manifest");
      return [args] { return run_simulate(*args); };
    }};

}  // namespace
