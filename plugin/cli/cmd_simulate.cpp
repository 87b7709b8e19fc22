// `omnimeter simulate --rig FILE --experiment NAME --seed N --out DIR [--step-deg D]`: renders a
// recorded sequence of the simulated rig (docs/simulation.md). Progress goes to stderr when it is
// a terminal; one summary line goes to stdout.
#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <memory>

#include "core/sim/experiments.hpp"
#include "core/sim/rig.hpp"
#include "plugin/cli/command.hpp"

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
};

int run_simulate(const SimulateArgs& args) {
  const omni::sim::Rig rig =
      args.rig.empty() ? omni::sim::load_default_rig() : omni::sim::load_rig(args.rig);
  omni::sim::RunOptions options;
  options.plan.experiment = args.experiment;
  options.plan.seed = args.seed_given ? args.seed : rig.seed;
  options.plan.step_deg = args.step_deg;
  options.out_dir = args.out;
  options.threads = args.threads;
  options.max_frames = args.max_frames;
  options.image_format = args.image_format;
  options.write_truth = !args.no_truth;
  if (::isatty(STDERR_FILENO)) {
    options.progress = [](size_t done, size_t total) {
      const int width = 40;
      const int filled = total ? static_cast<int>(width * done / total) : width;
      std::fprintf(stderr, "\r  rendering [%-*s] %zu/%zu", width, std::string(filled, '#').c_str(),
                   done, total);
      if (done == total) std::fprintf(stderr, "\n");
      std::fflush(stderr);
    };
  }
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
      app.add_option("--rig", args->rig, "Rig file (default: share/rigs/paper-2024.json)")
          ->check(CLI::ExistingFile);
      app.add_option("--experiment", args->experiment, "Experiment to render")
          ->required()
          ->check(CLI::IsMember(omni::sim::experiment_names()));
      app.add_option("--seed", args->seed, "Random seed (encoder and image noise; default: rig's)")
          ->each([args](const std::string&) { args->seed_given = true; });
      app.add_option("--out", args->out, "Output sequence folder (created)")->required();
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
