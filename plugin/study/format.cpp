// Human-readable tables of a study's JSON (the keys are documented in docs/accuracy.md).
#include <fmt/format.h>

#include <string>

#include "plugin/study/study.hpp"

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
  out += fmt::format("{} over {} seed(s) on rig {} ({} failed)\n", exp, r.value("seeds", 0),
                     r.value("rig", ""), r["failed_seeds"].size());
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
  out += fmt::format("{:<28} {:>14} {:>14} {:>10} {:>12} {:>10}\n", "calibration/pose",
                     "mean |e| mm", "max |e| mm", "points", "coverage95", "NEES");
  const json& methods = r["methods"];
  for (const char* name : {"paper", "bundle", "bundle_inside"}) {
    if (!methods.contains(name)) continue;
    const json& m = methods[name];
    out += fmt::format("{:<28} {:>14.4f} {:>14.4f} {:>10} {:>12} {:>10}\n",
                       std::string(name) + (std::string(name) == "paper" ? " (seed's)" : " (ours)"),
                       num(m, "mean_abs_err_mm"), num(m, "max_abs_err_mm"), m.value("points", 0),
                       m.contains("coverage95") ? fmt::format("{:.3f}", num(m, "coverage95")) : "-",
                       m.contains("nees_mean") ? fmt::format("{:.2f}", num(m, "nees_mean")) : "-");
  }
  if (r.contains("ablation")) {
    out += "ablation (calibration/pose):\n";
    for (const auto& [name, m] : r["ablation"].items()) {
      out += fmt::format("  {:<26} {:>14.4f} {:>14.4f} {:>10}\n", name, num(m, "mean_abs_err_mm"),
                         num(m, "max_abs_err_mm"), m.value("points", 0));
    }
  }
  if (exp == "V7" && methods.contains("bundle")) {
    for (const char* name : {"paper", "bundle"}) {
      const json& m = methods[name];
      out += fmt::format("{}: max |dl| {:.4f} mm, |dl| <= {:.4f} mm + L/{}\n", name,
                         num(m, "max_abs_dl_mm"), num(m, "A_mm"),
                         m["K"].is_number() ? fmt::format("{:.0f}", num(m, "K")) : "inf");
    }
  }
  return out;
}

std::string format_demo_table(const json& r) {
  std::string out;
  const json& seeds = r["per_seed"];
  if (seeds.empty()) return "no seed gave a result\n";
  const json& s = seeds.front();
  if (!s.contains("paper") || !s.contains("bundle")) return "incomplete result\n";
  const json& ours = s["bundle"]["distances"];
  const json& paper = s["paper"]["distances"];
  out += fmt::format("{:>4} {:>14} {:>14} {:>14} {:>12} {:>12}\n", "#", "true (mm)", "ours (mm)",
                     "seed's (mm)", "ours err", "seed's err");
  const size_t n = std::min(ours.size(), paper.size());
  for (size_t k = 0; k < n; ++k) {
    out += fmt::format("{:>4} {:>14.3f} {:>14.3f} {:>14.3f} {:>+12.3f} {:>+12.3f}\n", k + 1,
                       ours[k]["true_mm"].get<double>(), ours[k]["measured_mm"].get<double>(),
                       paper[k]["measured_mm"].get<double>(), ours[k]["error_mm"].get<double>(),
                       paper[k]["error_mm"].get<double>());
  }
  const json& m = r["methods"];
  out += fmt::format(
      "mean |error|: ours {:.3f} mm, the seed's method {:.3f} mm (the seed reports "
      "0.36 mm on its rig)\n",
      num(m["bundle"], "mean_abs_err_mm"), num(m["paper"], "mean_abs_err_mm"));
  if (m.contains("bundle_inside")) {
    out +=
        fmt::format("with the inside-out bundle (main camera alone, static targets): {:.3f} mm\n",
                    num(m["bundle_inside"], "mean_abs_err_mm"));
  }
  if (m["bundle"].contains("coverage95")) {
    out += fmt::format(
        "our uncertainty: {:.0f} % of points inside their 95 % ellipsoid, mean "
        "normalised error {:.2f} (3 expected)\n",
        100 * num(m["bundle"], "coverage95"), num(m["bundle"], "nees_mean"));
  }
  return out;
}

}  // namespace omni::study
