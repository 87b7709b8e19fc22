// Pieces shared by the studies on one rig (study.cpp) and over random rigs (random_study.cpp):
// the work folder, rendering one experiment into a sequence folder.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/calibration/bundle.hpp"
#include "core/calibration/sequence_calibration.hpp"
#include "core/sim/rig.hpp"
#include "plugin/study/study.hpp"

namespace omni::study {
struct MethodScore;  // scoring.hpp
}

namespace omni::study::detail {

/// The folder the sequences are rendered into: `dir` (created), or a new temporary folder
/// (removed at destruction unless `keep`). Throws omni::Error if it cannot be created.
class WorkDir {
 public:
  WorkDir(const std::string& dir, bool keep);
  ~WorkDir();
  WorkDir(const WorkDir&) = delete;
  WorkDir& operator=(const WorkDir&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  bool remove_ = false;
};

/// Renders `experiment` of `rig` with noise seed `seed` into `dir`/`experiment` and returns that
/// folder; `report` (may be empty) gets "render EXP done/total" every 16 frames.
std::string render_sequence(const sim::Rig& rig, const std::string& experiment, uint64_t seed,
                            double calib_step_deg, const std::string& dir, int threads,
                            const std::function<void(const std::string&)>& report);

/// The bundle options of a study: the defaults, with options.repeatability_deg when given.
BundleOptions bundle_options(const StudyOptions& options);

/// The four calibrations a study compares, in this order.
inline const char* const kMethods[] = {"paper", "bundle", "bundle_inside", "bundle_joint"};

/// Every method's calibration from one pair of calibration runs, or its refusal.
struct MethodCalibrations {
  std::map<std::string, Calibration> accepted;  ///< method -> calibration
  std::map<std::string, std::string> refused;   ///< method -> the reason (the error's text)
  SequenceCalibrationReport outside_report, inside_report;  ///< detection of the two runs
};

/// Detects the outside-in run `outside` (board from its rig copy) and the inside-out run
/// `inside`, then calibrates with each of kMethods ("bundle" = outside-in). A method that throws
/// omni::Error — a quality refusal, or data it cannot use (its run's detection failed) — is
/// recorded in `refused` with the reason; the others go on.
MethodCalibrations calibrate_all(const std::string& outside, const std::string& inside,
                                 const BundleOptions& options,
                                 const std::function<void(const std::string&)>& report);

/// The study over random rigs (`omnimeter study RANDOM`): options.seeds rigs from
/// options.first_seed. JSON keys: docs/accuracy.md "Random rigs".
nlohmann::json run_random_study(const StudyOptions& options);

/// The tests the random study measures on every rig.
inline const char* const kRandomTests[] = {"T2", "R29"};
/// The method whose NEES spread decides how many calibrations a random rig gets (the
/// instrument's own; StudyOptions::nees_spread_target).
inline constexpr const char* kJudgedMethod = "bundle_joint";

// --- the random study's checkpoint (checkpoint.cpp) -----------------------------------------

/// The spread of kJudgedMethod's NEES mean (nees_sampling_sigma_shared) on each of kRandomTests
/// as a rig's JSON holds them; NaN where it has none (the method was refused).
std::vector<double> judged_spreads(const nlohmann::json& rig);

/// The settings a random rig's result depends on (not the thread count, which changes no
/// result); the adaptive count's keys only when it is on, so a fixed-count study writes what it
/// always did.
nlohmann::json checkpoint_settings(const StudyOptions& options);

/// Writes one finished rig (its result `rig` and its points' scores `pooled`) to `path`,
/// atomically, with checkpoint_settings(options).
void write_rig_checkpoint(const std::string& path, const StudyOptions& options,
                          const nlohmann::json& rig,
                          const std::map<std::string, MethodScore>& pooled);

/// Reads a rig written by write_rig_checkpoint for seed `seed`. Its settings must be these
/// options'; a fixed-count study's rig is read by an adaptive study when its count is the
/// adaptive study's first and already met the target (it would have stopped there). Else
/// FormatError naming the file and the field.
void read_rig_checkpoint(const std::string& path, uint64_t seed, const StudyOptions& options,
                         nlohmann::json* rig, std::map<std::string, MethodScore>* pooled);

}  // namespace omni::study::detail
