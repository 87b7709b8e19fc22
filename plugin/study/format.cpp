// Human-readable tables of a study's JSON (the keys are documented in docs/accuracy.md).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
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

// The table of a random study (`omnimeter study RANDOM`): per rig and method its verdict and
// figures, then every method's points pooled over the rigs.
std::string format_random_study(const json& r) {
  std::string out = fmt::format(
      "RANDOM over {} rig(s) from seed {}; harmonics the data cannot see under a {} deg amplitude "
      "bound; points refused above a largest sigma of {} mm (0: no limit)\n",
      r.value("rigs", 0), r.value("first_seed", 0), r.value("harmonic_bound_deg", 0.0),
      r.value("max_point_sigma_mm", 0.0));
  if (r.value("nees_spread_target", 0.0) > 0) {
    out += fmt::format(
        "C: calibrations per rig, from {} and added until the sd of {}'s NEES mean is at most {} "
        "on both tests (at most {}); {}\n",
        r.value("calibration_repeats", 0), r.value("judged_method", ""),
        r.value("nees_spread_target", 0.0), r.value("max_calibration_repeats", 0),
        r.value("rigs_above_nees_spread_target", 0) == 0
            ? std::string("every judged rig met it")
            : fmt::format("{} rig(s) left above it at the most",
                          r.value("rigs_above_nees_spread_target", 0)));
  } else {
    out += fmt::format("C: calibrations per rig ({}, fixed)\n", r.value("calibration_repeats", 0));
  }
  out += fmt::format(
      "{:>6} {:>3} {:<14} {:<10} {:>9} {:>9} {:>7} {:>7} {:>6} {:>9} {:>9} {:>7} {:>7} {:>6} "
      "{:>6}\n",
      "rig", "C", "method", "status", "T2 mean", "T2 max", "NEES", "cov95", "sd", "R29 mean",
      "R29 max", "NEES", "cov95", "sd", "silent");
  for (const json& rig : r["per_rig"]) {
    const std::string id = std::to_string(rig.value("rig_seed", 0));
    if (rig.contains("error")) {
      out += fmt::format("{:>6} no result: {}\n", id, rig["error"].get<std::string>());
      continue;
    }
    for (const auto& [name, m] : rig["methods"].items()) {
      if (m.value("refused", false)) {
        std::string why = m.value("reason", "");
        if (why.size() > 90) why = why.substr(0, 87) + "...";
        out += fmt::format("{:>6} {:>3} {:<14} refused: {}\n", id,
                           rig.value("calibration_repeats", 0), name, why);
        continue;
      }
      // "within": issue 11's bounds met on both tests; "outside": not, but the NEES means lie
      // within 99 % of their own spread (sd); "off": not even that; "comparison": a method no
      // face measures with (its points are compared, not reported); "no points": every point
      // refused (its σ above the limit).
      const bool none =
          num(m["T2"], "uncertainty_points") == 0 && num(m["R29"], "uncertainty_points") == 0;
      const char* status = m.contains("refused_for_measuring")           ? "comparison"
                           : none                                        ? "no points"
                           : m.value("within_bounds_on_both", false)     ? "within"
                           : m.value("consistent_shared_on_both", false) ? "outside"
                                                                         : "off";
      out += fmt::format(
          "{:>6} {:>3} {:<14} {:<10} {:>9.4f} {:>9.4f} {:>7.2f} {:>7.3f} {:>6.3f} {:>9.4f} "
          "{:>9.4f} {:>7.2f} {:>7.3f} {:>6.3f} {:>6}\n",
          id, rig.value("calibration_repeats", 0), name, status, num(m["T2"], "mean_abs_err_mm"),
          num(m["T2"], "max_abs_err_mm"), num(m["T2"], "nees_mean"), num(m["T2"], "coverage95"),
          num(m["T2"], "nees_sampling_sigma_shared"), num(m["R29"], "mean_abs_err_mm"),
          num(m["R29"], "max_abs_err_mm"), num(m["R29"], "nees_mean"), num(m["R29"], "coverage95"),
          num(m["R29"], "nees_sampling_sigma_shared"), m.value("silent_failures", 0));
    }
  }
  out += "all rigs (accepted calibrations' points pooled):\n";
  for (const auto& [name, m] : r["methods"].items()) {
    out += fmt::format(
        "  {:<14} accepted {:>3}, refused {:>3}, silent failures {:>4}; T2 NEES {:.2f} cov95 "
        "{:.3f}; R29 NEES {:.2f} cov95 {:.3f}{}\n",
        name, m.value("accepted", 0), m.value("refused", 0), m.value("silent_failures", 0),
        num(m["T2"], "nees_mean"), num(m["T2"], "coverage95"), num(m["R29"], "nees_mean"),
        num(m["R29"], "coverage95"), m.value("honest_on_both", false) ? " (honest)" : "");
  }
  return out;
}

}  // namespace

std::string format_study(const json& r) {
  std::string out;
  const std::string exp = r.value("experiment", "");
  if (exp == "RANDOM") return format_random_study(r);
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
