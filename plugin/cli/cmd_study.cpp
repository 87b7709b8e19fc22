// `omnimeter study T1|T2|R29|V7`: renders, calibrates both ways, measures, prints the table and
// writes JSON (docs/accuracy.md).
#include <unistd.h>

#include <cstdio>
#include <iostream>

#include "core/io/atomic_file.hpp"
#include "plugin/cli/command.hpp"
#include "plugin/study/study.hpp"

namespace {

struct Args {
  omni::study::StudyOptions study;
  std::string json_path;
};

omni::cli::Registrar reg{
    "study",
    "Run an accuracy experiment (T1, T2, R29, V7) on the simulated reference rig or a --rig, or "
    "T2 + R29 on random rigs (RANDOM)",
    [](CLI::App& app) -> omni::cli::RunFn {
      auto a = std::make_shared<Args>();
      app.add_option("experiment", a->study.experiment, "T1, T2, R29, V7 or RANDOM")->required();
      auto* seeds = app.add_option("--seeds", a->study.seeds, "independent repetitions")
                        ->capture_default_str();
      app.add_option("--rigs", a->study.seeds, "RANDOM: number of random rigs (one per seed)")
          ->excludes(seeds);
      app.add_option("--first-seed", a->study.first_seed,
                     "seed of the first repetition (RANDOM: of the first rig)")
          ->capture_default_str();
      app.add_option("--rig", a->study.rig_path,
                     "rig file (default: the simulated reference rig share/rigs/paper-2024.json)");
      app.add_option("--work", a->study.work_dir,
                     "folder for the rendered sequences (default: temp)");
      app.add_flag("--keep", a->study.keep_images, "keep the rendered sequences");
      app.add_option("--calib-step-deg", a->study.calib_step_deg, "outside-in sweep step")
          ->capture_default_str();
      app.add_option("--threads", a->study.threads, "rendering threads")->capture_default_str();
      app.add_option("--repeats", a->study.measure_repeats,
                     "RANDOM: render and measure T2 and R29 this many times per rig (other "
                     "noise, the same calibration)")
          ->capture_default_str();
      app.add_option("--points-per-test", a->study.points_per_test,
                     "RANDOM: repeat each test beyond --repeats until it has this many points "
                     "(T2 has 10 a run, R29 29; at most 100 repetitions; 0: --repeats only)")
          ->capture_default_str();
      app.add_option("--calibration-repeats", a->study.calibration_repeats,
                     "RANDOM: render and calibrate the calibration runs this many times per rig "
                     "(other noise); repetition k is measured with calibration k mod this "
                     "(at most --repeats)")
          ->capture_default_str();
      app.add_option("--nees-spread-target", a->study.nees_spread_target,
                     "RANDOM: add calibrations to a rig until the sd of the joint bundle's NEES "
                     "mean is at most this on both tests (0: --calibration-repeats, fixed)")
          ->check(CLI::NonNegativeNumber)
          ->capture_default_str();
      app.add_option("--max-calibration-repeats", a->study.max_calibration_repeats,
                     "RANDOM: the most calibrations --nees-spread-target may add up to")
          ->capture_default_str();
      app.add_option("--checkpoint", a->study.checkpoint_dir,
                     "RANDOM: write each finished rig into this folder and read the rigs found "
                     "there instead of running them again (resumes an interrupted study; the "
                     "settings must match)");
      app.add_option("--json", a->json_path, "write the result as JSON");
      app.add_option("--repeatability-deg", a->study.repeatability_deg,
                     "override the encoder repeatability sigma [deg] of every bundle (printed "
                     "when used; default: the calibration's own)");
      app.add_option("--harmonic-bound-deg", a->study.harmonic_bound_deg,
                     "the stage's bound on each encoder harmonic's amplitude [deg]: the prior "
                     "of harmonics a bundle's data cannot see (0: fixed at zero)")
          ->check(CLI::NonNegativeNumber)
          ->capture_default_str();
      app.add_option("--max-sigma-mm", a->study.max_point_sigma_mm,
                     "refuse points whose largest sigma exceeds this [mm] (default: "
                     "1 mm / 5, the study's failure threshold over 5 sigma; 0: no limit)")
          ->check(CLI::NonNegativeNumber)
          ->capture_default_str();
      return [a] {
        const bool tty = ::isatty(STDERR_FILENO) != 0;
        a->study.progress = [tty](const std::string& what, int s, int n) {
          if (tty) {
            std::fprintf(stderr, "\r\033[Kseed %d/%d: %s", s + 1, n, what.c_str());
          }
        };
        if (a->study.repeatability_deg >= 0) {
          std::printf(
              "study: encoder repeatability %.5f deg on both axes, given by "
              "--repeatability-deg\n",
              a->study.repeatability_deg);
        }
        const nlohmann::json r = omni::study::run_study(a->study);
        if (tty) std::fprintf(stderr, "\r\033[K");
        std::cout << omni::study::format_study(r);
        if (!a->json_path.empty()) omni::io::write_file_atomic(a->json_path, r.dump(2) + "\n");
        if (r.contains("per_rig")) return 0;  // RANDOM: every rig is reported, refused or not
        return r["per_seed"].empty() ? 1 : 0;
      };
    }};

}  // namespace
