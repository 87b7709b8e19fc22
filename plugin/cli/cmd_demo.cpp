// `omnimeter demo`: the main job on the embedded default (make demo). Renders the reference rig's
// calibration runs and the seed's rail test, calibrates with the seed's method and with the bundle,
// measures the rail both ways, and prints a table like the seed's Table 2.
#include <unistd.h>

#include <chrono>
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
    "demo", "Measure the seed's rail test on the simulated reference rig, ours against the seed's",
    [](CLI::App& app) -> omni::cli::RunFn {
      auto a = std::make_shared<Args>();
      a->study.experiment = "T2";
      a->study.seeds = 1;
      app.add_option("--seed", a->study.first_seed, "random seed of the rendering")
          ->capture_default_str();
      app.add_option("--rig", a->study.rig_path, "rig file (default share/rigs/paper-2024.json)");
      app.add_option("--calib-step-deg", a->study.calib_step_deg, "outside-in sweep step")
          ->capture_default_str();
      app.add_option("--json", a->json_path, "write the result as JSON");
      return [a] {
        const auto t0 = std::chrono::steady_clock::now();
        std::cout << "omnimeter demo: the seed's rail test (Table 2) on the simulated rig "
                     "paper-2024, rendered on pixels\n"
                  << "  1. render the calibration runs: outside-in (4 auxiliary cameras watch a "
                     "board on the stage, both axes turn) and inside-out (the main camera sees "
                     "static targets)\n"
                  << "  2. calibrate the axes: the seed's PCA + circle fit, and our bundle "
                     "adjustment (axes, encoder errors)\n"
                  << "  3. render the rail, measure each position: the seed's P4P on the 4 corner "
                     "dots, ours on all 49 dots\n"
                  << std::flush;
        const bool tty = ::isatty(STDERR_FILENO) != 0;
        std::string last;
        a->study.progress = [tty, &last](const std::string& what, int, int) {
          if (tty) {
            std::fprintf(stderr, "\r\033[K  %s", what.c_str());
          } else {
            // "render T2 16/382" -> "render T2": one line per stage, not per frame.
            const size_t slash = what.rfind('/');
            const size_t space = slash == std::string::npos ? slash : what.rfind(' ', slash);
            const std::string stage = space == std::string::npos ? what : what.substr(0, space);
            if (stage != last) std::fprintf(stderr, "  %s\n", stage.c_str());
            last = stage;
          }
        };
        const nlohmann::json r = omni::study::run_study(a->study);
        if (tty) std::fprintf(stderr, "\r\033[K");
        if (!r["failed_seeds"].empty()) {
          std::cout << "failed: " << r["failed_seeds"].dump() << "\n";
          return 1;
        }
        std::cout << "\nDistances from the first rail position, measured against true:\n"
                  << omni::study::format_demo_table(r);
        const double s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        std::cout << "done in " << static_cast<int>(s) << " s\n";
        if (!a->json_path.empty()) omni::io::write_file_atomic(a->json_path, r.dump(2) + "\n");
        return 0;
      };
    }};

}  // namespace
