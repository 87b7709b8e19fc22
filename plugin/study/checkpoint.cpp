// The random study's checkpoint (`omnimeter study RANDOM --checkpoint DIR`): one finished rig per
// file, its result and its points' scores, with the settings the result depends on, so that an
// interrupted study resumes and ends with the result of an uninterrupted one (docs/accuracy.md
// "Random rigs").
#include <fmt/format.h>

#include <cmath>
#include <fstream>

#include "core/common/error.hpp"
#include "core/io/atomic_file.hpp"
#include "plugin/study/scoring.hpp"
#include "plugin/study/study_detail.hpp"

namespace omni::study::detail {
using nlohmann::json;

namespace {

constexpr const char* kCheckpointFormat = "omnimeter.study-rig";

}  // namespace

std::vector<double> judged_spreads(const json& rig) {
  std::vector<double> sigma;
  for (const char* e : kRandomTests) {
    double v = std::nan("");
    if (rig.contains("methods") && rig["methods"].contains(kJudgedMethod)) {
      const json& m = rig["methods"][kJudgedMethod];
      if (m.contains(e) && m[e].contains("nees_sampling_sigma_shared") &&
          m[e]["nees_sampling_sigma_shared"].is_number()) {
        v = m[e]["nees_sampling_sigma_shared"].get<double>();
      }
    }
    sigma.push_back(v);
  }
  return sigma;
}

json checkpoint_settings(const StudyOptions& o) {
  json j = {{"calib_step_deg", o.calib_step_deg},
            {"measure_repeats", o.measure_repeats},
            {"points_per_test", o.points_per_test},
            {"calibration_repeats", o.calibration_repeats},
            {"harmonic_bound_deg", o.harmonic_bound_deg},
            {"max_point_sigma_mm", o.max_point_sigma_mm},
            {"repeatability_override_deg",
             o.repeatability_deg >= 0 ? json(o.repeatability_deg) : json(nullptr)}};
  if (o.nees_spread_target > 0) {
    j["nees_spread_target"] = o.nees_spread_target;
    j["max_calibration_repeats"] = o.max_calibration_repeats;
  }
  return j;
}

void write_rig_checkpoint(const std::string& path, const StudyOptions& o, const json& rig,
                          const std::map<std::string, MethodScore>& pooled) {
  json p = json::object();
  for (const auto& [key, score] : pooled) p[key] = score_to_json(score);
  const json doc = {{"format", kCheckpointFormat},
                    {"version", 1},
                    {"settings", checkpoint_settings(o)},
                    {"rig", rig},
                    {"pooled", p}};
  io::write_file_atomic(path, doc.dump() + "\n");
}

void read_rig_checkpoint(const std::string& path, uint64_t seed, const StudyOptions& o, json* rig,
                         std::map<std::string, MethodScore>* pooled) {
  std::ifstream in(path);
  json doc;
  try {
    doc = json::parse(in);
  } catch (const json::exception& e) {
    throw FormatError(path, "", std::string("not a study checkpoint: ") + e.what());
  }
  if (!doc.is_object() || doc.value("format", "") != kCheckpointFormat ||
      doc.value("version", 0) != 1) {
    throw FormatError(path, "format",
                      std::string("expected \"") + kCheckpointFormat + "\" version 1");
  }
  const json mine = checkpoint_settings(o);
  if (!doc.contains("settings") || !doc["settings"].is_object()) {
    throw FormatError(path, "settings", "expected an object");
  }
  // A rig of a study with a fixed calibration count is this adaptive study's result when that
  // count is this study's first and already met its target: this study would have stopped
  // there (checked below, once the rig is read).
  const bool from_fixed =
      o.nees_spread_target > 0 && !doc["settings"].contains("nees_spread_target");
  for (const auto& [key, value] : mine.items()) {
    if (from_fixed && (key == "nees_spread_target" || key == "max_calibration_repeats")) continue;
    if (!doc["settings"].contains(key) || doc["settings"][key] != value) {
      throw FormatError(
          path, "settings." + key,
          "written by a study run with " +
              (doc["settings"].contains(key) ? doc["settings"][key].dump() : std::string("none")) +
              ", this run has " + value.dump() +
              ": give another --checkpoint folder, or remove the file");
    }
  }
  if (!doc.contains("rig") || !doc["rig"].is_object() ||
      doc["rig"].value("rig_seed", uint64_t{0}) != seed) {
    throw FormatError(path, "rig.rig_seed", "expected " + std::to_string(seed));
  }
  if (!doc.contains("pooled") || !doc["pooled"].is_object()) {
    throw FormatError(path, "pooled", "expected an object");
  }
  *rig = doc["rig"];
  if (from_fixed) {
    const std::vector<double> sigma = judged_spreads(*rig);
    if (calibrations_needed(o.calibration_repeats, sigma, o.nees_spread_target,
                            o.max_calibration_repeats) != o.calibration_repeats) {
      throw FormatError(
          path, std::string("rig.methods.") + kJudgedMethod,
          fmt::format("written by a study with {} calibrations and no nees_spread_target; its "
                      "NEES spread (T2 {:.3f}, R29 {:.3f}) is above this run's target {}: give "
                      "another --checkpoint folder, or remove the file",
                      o.calibration_repeats, sigma[0], sigma[1], o.nees_spread_target));
    }
  }
  if (!rig->contains("calibration_repeats")) (*rig)["calibration_repeats"] = o.calibration_repeats;
  for (const auto& [key, value] : doc["pooled"].items()) {
    (*pooled)[key] = score_from_json(value, path, "pooled." + key);
  }
}

}  // namespace omni::study::detail
