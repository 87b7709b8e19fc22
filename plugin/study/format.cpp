// Human-readable tables of a study's JSON (the keys are documented in docs/accuracy.md).
#include <fmt/format.h>

#include <algorithm>
#include <limits>
#include <string>
#include <vector>

#include "plugin/study/study.hpp"
#include "plugin/study/study_detail.hpp"

namespace omni::study {
using nlohmann::json;

namespace {
double num(const json& j, const char* key) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : std::nan("");
}
}  // namespace

std::string format_study(const json& r) {
  std::string out;
  const std::string exp = r.value("experiment", "");
  if (exp == "RANDOM") return detail::format_random_study(r);
  out += fmt::format("{} over {} seed(s) on rig {} ({} failed)\n", exp, r.value("seeds", 0),
                     r.value("rig", ""), r["failed_seeds"].size());
  for (const auto& seed : r["per_seed"]) {
    if (!seed.contains("refused")) continue;
    for (const auto& [method, why] : seed["refused"].items()) {
      out += fmt::format("seed {}: {} refused: {}\n", seed.value("seed", 0), method,
                         why.get<std::string>());
    }
  }
  if (r.contains("rig_problems")) {
    for (const auto& p : r["rig_problems"]) {
      out += "warning: the rig is not sensible: " + p.get<std::string>() + "\n";
    }
  }
  if (exp == "T1") {
    out += fmt::format("{:<16} {:>10} {:>10} {:>12} {:>10} {:>10} {:>12} {:>10}\n", "method",
                       "ax1 dir°", "ax1 pos mm", "ax1 xfer mm", "ax2 dir°", "ax2 pos mm",
                       "ax2 xfer mm", "enc err°");
    for (const auto& [name, m] : r["methods"].items()) {
      out += fmt::format(
          "{:<16} {:>10.5f} {:>10.4f} {:>12.4f} {:>10.5f} {:>10.4f} {:>12.4f} {:>10}\n", name,
          num(m, "axis1_dir_err_deg"), num(m, "axis1_pos_err_mm"), num(m, "axis1_transfer_err_mm"),
          num(m, "axis2_dir_err_deg"), num(m, "axis2_pos_err_mm"), num(m, "axis2_transfer_err_mm"),
          m.contains("encoder_model_err_deg")
              ? fmt::format("{:.5f}", num(m, "encoder_model_err_deg"))
              : std::string("-"));
    }
    return out;
  }
  if (r.contains("max_point_sigma_mm")) {
    out += fmt::format("points refused above a largest sigma of {} mm (0: no limit)\n",
                       num(r, "max_point_sigma_mm"));
  }
  out +=
      fmt::format("{:<28} {:>14} {:>14} {:>10} {:>12} {:>10} {:>9} {:>7}\n", "calibration/pose",
                  "mean |e| mm", "max |e| mm", "points", "coverage95", "NEES", "refused", "silent");
  const json& methods = r["methods"];
  for (const char* name : {"paper", "bundle", "bundle_inside", "bundle_joint"}) {
    if (!methods.contains(name)) continue;
    const json& m = methods[name];
    // "refused": frames measured with a failure status (their point refused, e.g. its σ above
    // the limit); "silent": points or distances off by more than 5σ or 1 mm (scoring.hpp).
    out += fmt::format("{:<28} {:>14.4f} {:>14.4f} {:>10} {:>12} {:>10} {:>9} {:>7}\n",
                       std::string(name) + (std::string(name) == "paper" ? " (seed's)" : " (ours)"),
                       num(m, "mean_abs_err_mm"), num(m, "max_abs_err_mm"), m.value("points", 0),
                       m.contains("coverage95") ? fmt::format("{:.3f}", num(m, "coverage95")) : "-",
                       m.contains("nees_mean") ? fmt::format("{:.2f}", num(m, "nees_mean")) : "-",
                       m.value("failed_frames", 0), m.value("silent_failures", 0));
  }
  if (r.contains("ablation")) {
    out += "ablation (calibration/pose):\n";
    for (const auto& [name, m] : r["ablation"].items()) {
      out += fmt::format("  {:<26} {:>14.4f} {:>14.4f} {:>10}\n", name, num(m, "mean_abs_err_mm"),
                         num(m, "max_abs_err_mm"), m.value("points", 0));
    }
  }
  if (exp == "V7") {
    for (const char* name : {"paper", "bundle", "bundle_inside", "bundle_joint"}) {
      if (!methods.contains(name) || !methods[name].contains("A_mm")) continue;
      const json& m = methods[name];
      out += fmt::format("{}: max |dl| {:.4f} mm, |dl| <= {:.4f} mm + L/{}\n", name,
                         num(m, "max_abs_dl_mm"), num(m, "A_mm"),
                         m["K"].is_number() ? fmt::format("{:.0f}", num(m, "K")) : "inf");
    }
  }
  return out;
}

std::string format_demo_table(const json& r) {
  struct Column {
    const char* key;    // the study's method name
    const char* label;  // the table's heading
    const char* what;   // the legend line
  };
  static const Column kColumns[] = {
      {"paper", "seed's", "PCA + Kasa calibration (aux cameras), P4P on the 4 corner dots"},
      {"bundle", "ours A",
       "bundle calibration on the same aux-camera images, all 49 dots, bias-corrected"},
      {"bundle_inside", "ours B",
       "bundle calibration inside-out (main camera alone), all 49 dots, bias-corrected"},
      {"bundle_joint", "ours C", "joint bundle of both calibration runs, measured as A and B"}};
  const json& seeds = r["per_seed"];
  if (seeds.empty()) return "no seed gave a result\n";
  const json& s = seeds.front();
  // A method the seed has no distances for was refused (or failed): it is named with its reason,
  // never left out silently; the table shows the others.
  std::vector<const Column*> shown;
  std::string out;
  for (const Column& c : kColumns) {
    if (s.contains(c.key) && s[c.key].contains("distances") && !s[c.key]["distances"].empty()) {
      shown.push_back(&c);
      out += fmt::format("  {}: {}\n", c.label, c.what);
    } else {
      std::string why = "no result";
      if (s.contains("refused") && s["refused"].contains(c.key)) {
        why = "refused: " + s["refused"][c.key].get<std::string>();
      } else if (s.contains(c.key) && s[c.key].value("failed_frames", 0) > 0) {
        why = fmt::format(
            "calibrated, but {} of its points refused ({})", s[c.key]["failed_frames"].get<int>(),
            r.value("max_point_sigma_mm", 0.0) > 0
                ? fmt::format("largest sigma above {} mm, or no pose", num(r, "max_point_sigma_mm"))
                : std::string("no pose"));
      }
      out += fmt::format("  {}: {}: {}\n", c.label, c.what, why);
    }
  }
  if (shown.empty()) return out + "no method gave a result\n";
  out += fmt::format("{:>3} {:>11}", "#", "true mm");
  for (const Column* c : shown)
    out += fmt::format(" {:>11} {:>9}", std::string(c->label) + " mm", "err");
  out += "\n";
  size_t n = std::numeric_limits<size_t>::max();
  for (const Column* c : shown) n = std::min(n, s[c->key]["distances"].size());
  for (size_t k = 0; k < n; ++k) {
    out += fmt::format("{:>3} {:>11.3f}", k + 1,
                       s[shown.front()->key]["distances"][k]["true_mm"].get<double>());
    for (const Column* c : shown) {
      const json& d = s[c->key]["distances"][k];
      out += fmt::format(" {:>11.3f} {:>+9.3f}", d["measured_mm"].get<double>(),
                         d["error_mm"].get<double>());
    }
    out += "\n";
  }
  const json& m = r["methods"];
  out += "mean |error|:";
  for (size_t i = 0; i < shown.size(); ++i) {
    out += fmt::format("{} {} {:.3f} mm", i ? "," : "", shown[i]->label,
                       num(m[shown[i]->key], "mean_abs_err_mm"));
  }
  out += " (the seed reports 0.36 mm on its own rig)\n";
  for (const Column* c : shown) {
    if (std::string(c->key) == "paper") continue;  // the seed's method states no uncertainty
    out += fmt::format(
        "uncertainty of {}: {:.0f} % of points inside their 95 % ellipsoid, mean normalised "
        "error {:.2f} (3 expected)\n",
        c->label, 100 * num(m[c->key], "coverage95"), num(m[c->key], "nees_mean"));
  }
  return out;
}

}  // namespace omni::study
