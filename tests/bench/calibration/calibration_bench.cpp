// Benchmark of the calibration core (docs/calibration.md "Performance"). Prints JSON with stable
// keys and writes the same to --out FILE:
//   bundle_calibration_s   inside-out bundle calibration (solve + covariance) of 720 views × 49
//                          dots, synthetic point-level observations of the reference rig
//   bundle_calibration_cpu_s  the same in process CPU time (both threads; the wall time is
//                          meaningless on a shared, overloaded host)
//   bundle_solve_s, bundle_covariance_s, bundle_iterations, bundle_views, bundle_points
//   measure_frames_per_s   measure_sequence on a rendered T2 rail sequence (decode + detect +
//                          pose + measured point + CSV line), frames per second of wall time
//   decode_frames_per_s    bare image decoding of the same frames (the ceiling)
// It measures; it never asserts a time.
#include <unistd.h>
#include <chrono>
#include <cstring>
#include <ctime>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include <filesystem>

#include "core/calibration/bundle.hpp"
#include "core/io/sequence.hpp"
#include "core/measure/sequence_measurement.hpp"
#include "core/sim/experiments.hpp"
#include "core/sim/rig.hpp"
#include "core/vision/image_file.hpp"
#include "tests/bench/bench_main.hpp"
#include "tests/core/calibration/testkit/synthetic_rig.hpp"

int main(int argc, char** argv) {
  const omni::bench::Args args = omni::bench::parse_args("bench_calibration", argc, argv);
  try {
    const omni::testkit::SyntheticRig rig = omni::testkit::make_rig(true);
    std::mt19937 rng(42);
    const auto targets = omni::testkit::four_targets(rig);
    const auto readings = omni::testkit::readings_around({0, 90, 180, 270}, 8, 0.5, 1);
    omni::InsideOutData data = omni::testkit::simulate_inside_out(rig, targets, readings, rng);
    if (data.views.size() < 720) {
      std::cerr << "bench: only " << data.views.size() << " views visible\n";
      return 1;
    }
    data.views.resize(720);
    size_t points = 0;
    for (const auto& v : data.views) points += v.points_px.size();
    omni::BundleOptions opt;
    opt.pan_repeatability_rad = rig.repeatability_rad;
    opt.tilt_repeatability_rad = rig.repeatability_rad;
    opt.harmonics = omni::BundleOptions::Harmonics::Fixed;
    opt.num_threads = 2;
    omni::BundleReport report;
    const auto t0 = std::chrono::steady_clock::now();
    const std::clock_t c0 = std::clock();
    const omni::Calibration cal = omni::calibrate_bundle_inside_out(data, opt, nullptr, &report);
    const double total =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
    nlohmann::json j;
    j["bundle_calibration_s"] = total;
    j["bundle_calibration_cpu_s"] = cpu;  // both threads' CPU time: meaningful on a loaded host
    j["bundle_solve_s"] = report.solve_seconds;
    j["bundle_covariance_s"] = report.covariance_seconds;
    j["bundle_iterations"] = report.iterations;
    j["bundle_views"] = data.views.size();
    j["bundle_points"] = points;
    j["bundle_rms_px"] = cal.residuals.rms_px;
    {  // measurement vs bare decoding on a rendered rail sequence
      const std::string dir = (std::filesystem::temp_directory_path() /
                               ("omni_bench_calibration_t2_" + std::to_string(::getpid())))
                                  .string();
      std::filesystem::remove_all(dir);
      const omni::sim::Rig sim_rig = omni::sim::load_default_rig();
      omni::sim::RunOptions ro;
      ro.plan.experiment = "T2";
      ro.out_dir = dir;
      omni::sim::run_experiment(sim_rig, ro);
      omni::Calibration truth;
      truth.model = sim_rig.stage;
      const int repeats = 3;
      omni::MeasureSequenceOptions mo;
      mo.csv_path = dir + "/points.csv";
      size_t frames = 0;
      const auto m0 = std::chrono::steady_clock::now();
      for (int r = 0; r < repeats; ++r) frames += omni::measure_sequence(truth, dir, mo).size();
      const double measure_s =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - m0).count();
      const omni::io::Sequence seq = omni::io::read_sequence(dir);
      size_t decoded = 0;
      const auto d0 = std::chrono::steady_clock::now();
      for (int r = 0; r < repeats; ++r) {
        for (const auto& f : seq.frames) {
          const auto img = omni::vision::read_grey_image(seq.path_of(f.image));
          decoded += img.getWidth() > 0;
        }
      }
      const double decode_s =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - d0).count();
      j["measure_frames_per_s"] = frames / measure_s;
      j["decode_frames_per_s"] = decoded / decode_s;
      std::filesystem::remove_all(dir);
    }
    return omni::bench::emit("bench_calibration", j, args.out_path);
  } catch (const std::exception& e) {
    std::cerr << "bench_calibration: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
