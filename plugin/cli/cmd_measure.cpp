// `omnimeter measure --calibration FILE --sequence DIR --out points.csv [--json FILE] [--resume]
// [--pose all|p4p] [--tag TAG]... [--max-sigma-mm S]`: batch measurement of a recorded sequence
// (core/measure, docs/uncertainty.md). A frame that fails is a CSV row with its status and reason;
// `--resume` continues a killed run and ends with the same file. Progress on stderr when it is a
// terminal.

#include <cstdio>
#include <memory>

#include "core/calibration/calibration_file.hpp"
#include "core/measure/sequence_measurement.hpp"
#include "plugin/cli/command.hpp"
#include "plugin/cli/progress.hpp"

namespace {

struct MeasureArgs {
  std::string calibration, sequence, out, json, pose = "all";
  std::vector<std::string> tags;
  bool resume = false;
  double max_sigma_mm = 0;
};

int run_measure(const MeasureArgs& a) {
  const omni::Calibration cal = omni::read_calibration(a.calibration);
  omni::MeasureSequenceOptions opt;
  opt.csv_path = a.out;
  opt.json_path = a.json;
  opt.resume = a.resume;
  opt.tags = a.tags;
  opt.frame.max_sigma_m = a.max_sigma_mm * 1e-3;
  if (a.max_sigma_mm > 0) {
    std::printf(
        "measure: points whose largest sigma exceeds %.3f mm are refused (--max-sigma-mm)\n",
        a.max_sigma_mm);
  }
  opt.detect.pose.method = a.pose == "p4p" ? omni::vision::PoseOptions::Method::kCornerP4P
                                           : omni::vision::PoseOptions::Method::kAllDots;
  opt.progress = omni::cli::frame_progress("measuring");
  const std::vector<omni::MeasuredRow> rows = omni::measure_sequence(cal, a.sequence, opt);
  size_t ok = 0;
  for (const auto& r : rows) ok += r.point.ok();
  std::printf("measure: %zu frames, %zu measured, %zu failed -> %s%s%s\n", rows.size(), ok,
              rows.size() - ok, a.out.c_str(), a.json.empty() ? "" : ", ", a.json.c_str());
  return ok == rows.size() ? 0 : 4;
}

omni::cli::Registrar reg{
    "measure", "Measure every target frame of a recorded sequence -> CSV (mm) [+ JSON]",
    [](CLI::App& app) -> omni::cli::RunFn {
      auto args = std::make_shared<MeasureArgs>();
      app.add_option("--calibration", args->calibration, "Calibration file (calibrate axes)")
          ->required();
      app.add_option("--sequence", args->sequence, "Recorded sequence folder")->required();
      app.add_option("--out", args->out, "Points CSV to write (mm, mm², degrees)")->required();
      app.add_option("--json", args->json, "Also write the points as JSON");
      app.add_flag("--resume", args->resume,
                   "Continue an interrupted run: keep the frames already in --out");
      app.add_option("--pose", args->pose, "all (every dot, default) or p4p (the seed's corners)")
          ->check(CLI::IsMember({"all", "p4p"}));
      app.add_option("--tag", args->tags, "Measure only frames with this tag (repeatable)");
      app.add_option("--max-sigma-mm", args->max_sigma_mm,
                     "Refuse a point (status uncertain) whose largest sigma exceeds this [mm]; "
                     "for a tolerance T at k sigma give T/k (default 0: no limit)")
          ->check(CLI::NonNegativeNumber);
      app.footer("Exit code 4 when some frames failed (they are rows with a status and reason).");
      return [args] { return run_measure(*args); };
    }};

}  // namespace
