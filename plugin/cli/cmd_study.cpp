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
    "study", "Run an accuracy experiment (T1, T2, R29, V7) on the simulated reference rig",
    [](CLI::App& app) -> omni::cli::RunFn {
      auto a = std::make_shared<Args>();
      app.add_option("experiment", a->study.experiment, "T1, T2, R29 or V7")->required();
      app.add_option("--seeds", a->study.seeds, "independent repetitions")->capture_default_str();
      app.add_option("--first-seed", a->study.first_seed, "seed of the first repetition")
          ->capture_default_str();
      app.add_option("--rig", a->study.rig_path, "rig file (default share/rigs/paper-2024.json)");
      app.add_option("--work", a->study.work_dir,
                     "folder for the rendered sequences (default: temp)");
      app.add_flag("--keep", a->study.keep_images, "keep the rendered sequences");
      app.add_option("--calib-step-deg", a->study.calib_step_deg, "outside-in sweep step")
          ->capture_default_str();
      app.add_option("--threads", a->study.threads, "rendering threads")->capture_default_str();
      app.add_option("--json", a->json_path, "write the result as JSON");
      return [a] {
        const bool tty = ::isatty(STDERR_FILENO) != 0;
        a->study.progress = [tty](const std::string& what, int s, int n) {
          if (tty) {
            std::fprintf(stderr, "\r\033[Kseed %d/%d: %s", s + 1, n, what.c_str());
          }
        };
        const nlohmann::json r = omni::study::run_study(a->study);
        if (tty) std::fprintf(stderr, "\r\033[K");
        std::cout << omni::study::format_study(r);
        if (!a->json_path.empty()) omni::io::write_file_atomic(a->json_path, r.dump(2) + "\n");
        return r["per_seed"].empty() ? 1 : 0;
      };
    }};

}  // namespace
