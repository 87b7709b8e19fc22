// The accuracy study (docs/simulation.md "Experiments", docs/accuracy.md): render the reference
// rig's sequences, calibrate with the seed's method and with the bundle, measure, and score
// everything against the simulation's truth. The seed's method and ours always run on the same
// images.
//
//   T1   axis calibration: direction, position and transfer errors of both axes, encoder model
//   T2   rail test: errors of the 9 distances from the first position (the seed's Table 2)
//   R29  room test: errors of adjacent-position distances and of x, y, z per position
//   V7   length test: 5 lengths × 7 lines, largest |Δl| and the A + L/K line
//   RANDOM  T2 and R29 on random rigs (core/sim/random_rig.hpp), one rig per seed: per rig and
//        method refused (with the reason) or NEES, coverage95, errors and silent failures
//
// Methods compared: "paper" = the seed's calibration (PCA + Kåsa) and measurement (P4P on the four
// corner dots, centroids as centres); "bundle" = bundle calibration (outside-in) and all dots with
// the perspective-bias correction; "bundle_inside" = the bundle from the inside-out run (the main
// camera alone sees static targets), measured like "bundle"; "bundle_joint" = one bundle of both
// runs (calibrate_bundle_joint), measured like "bundle". The ablation crosses calibration × pose
// method.
#pragma once

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

namespace omni::study {

struct StudyOptions {
  std::string experiment = "T2";  ///< "T1", "T2", "R29", "V7" or "RANDOM"
  int seeds = 20;                 ///< independent repetitions (RANDOM: rigs, one per seed)
  uint64_t first_seed = 1;
  std::string rig_path;         ///< "" = share/rigs/paper-2024.json (RANDOM: must be "")
  std::string work_dir;         ///< where sequences are rendered ("" = a temporary folder)
  bool keep_images = false;     ///< keep the rendered sequences (else removed per seed)
  double calib_step_deg = 2.0;  ///< outside-in sweep step (the seed: 1°)
  int threads = 2;              ///< rendering threads
  /// RANDOM: T2 and R29 rendered and measured this many times per rig (other image and reading
  /// noise, the same calibration), so each rig's NEES and coverage rest on enough points.
  int measure_repeats = 1;
  /// RANDOM: each test is repeated beyond measure_repeats until it has this many frames with a
  /// true point (at most 100 repetitions), so a short test (T2: 10 points a run) is judged on as
  /// many points as a long one (R29: 29). 0: measure_repeats for every test.
  int points_per_test = 0;
  /// RANDOM: the calibration runs rendered and calibrated this many times per rig (other noise);
  /// measurement repetition k uses calibration k mod calibration_repeats. With as many
  /// calibrations as repetitions every repetition is an independent run of the whole instrument,
  /// so a rig's NEES judges Σ_p including its calibration part, which one calibration shared by
  /// every point cannot (docs/accuracy.md "Random rigs"). At most measure_repeats.
  int calibration_repeats = 1;
  /// RANDOM: when > 0, calibrations are added to a rig (calibrations_needed, scoring.hpp) until
  /// the spread of its bundle_joint NEES mean (nees_mean_sigma_shared) is at most this on both
  /// tests, or max_calibration_repeats are reached; each test is then repeated at least once per
  /// calibration. So every rig is judged where issue 11's bound (NEES 3 ± 0.6) is a known
  /// number of its own spreads wide (docs/accuracy.md "Random rigs"). 0: calibration_repeats.
  double nees_spread_target = 0;
  /// RANDOM: the most calibrations nees_spread_target may add up to (at most 100).
  int max_calibration_repeats = 40;
  /// RANDOM: a folder where each finished rig is written (rig-SEED.json, atomically); a rig
  /// found there is read instead of run again, so an interrupted study resumes where it stopped
  /// and ends with the result of an uninterrupted one. Its settings must be this study's (else
  /// FormatError naming the file and the setting). "" = none.
  std::string checkpoint_dir;
  /// Override of the encoder repeatability σ [deg] given to every bundle (< 0: none, the
  /// calibration's own); `omnimeter study` prints it when used.
  double repeatability_deg = -1;
  /// The stage's bound on each encoder harmonic's amplitude [deg] (BundleOptions::
  /// harmonic_bound_rad): the prior of harmonics a bundle's data cannot see. The default is the
  /// random rigs' range (docs/simulation.md), and the reference rig's harmonics lie within it.
  double harmonic_bound_deg = 0.03;
  /// The point σ limit of the measurement [mm] (FrameMeasureOptions::max_sigma_m): the
  /// study calls an error above 1 mm a failure whatever its σ, so it refuses, as a user with a
  /// 1 mm tolerance would, points whose largest σ is above 1 mm / 5 (they are counted as
  /// refused points, not measured ones). 0: no limit.
  double max_point_sigma_mm = 0.2;
  /// (what is being done, seed index, seeds total): called from the calling thread.
  std::function<void(const std::string&, int, int)> progress;
  /// Throws InvalidArgument naming the bad field.
  void check() const;
};

/// Runs the study; returns the JSON document (keys: docs/accuracy.md). Throws omni::Error on a
/// failure that leaves no result (a seed whose calibration fails is recorded and skipped).
nlohmann::json run_study(const StudyOptions& options);

/// The human-readable table of a study's JSON (what `omnimeter study` prints).
std::string format_study(const nlohmann::json& result);

/// The demo's table: per rail distance, the true value, ours, the seed's method, both errors
/// (from a T2 result with one seed).
std::string format_demo_table(const nlohmann::json& result);

}  // namespace omni::study
