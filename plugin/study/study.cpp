#include "plugin/study/study.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>

#include "core/calibration/bundle.hpp"
#include "core/calibration/calibration_metrics.hpp"
#include "core/calibration/paper_method.hpp"
#include "core/calibration/sequence_calibration.hpp"
#include "core/common/error.hpp"
#include "core/io/sequence.hpp"
#include "core/measure/sequence_measurement.hpp"
#include "core/sim/experiments.hpp"
#include "core/sim/rig.hpp"
#include "core/sim/rig_check.hpp"
#include "plugin/study/scoring.hpp"
#include "plugin/study/study_detail.hpp"

namespace omni::study {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr double kPi = 3.14159265358979323846;

// One pose method of the measurement (the ablation's rows).
struct PoseVariant {
  const char* name;
  vision::PoseOptions::Method method;
  bool bias_correction;
};
const PoseVariant kPoseVariants[] = {
    {"corners", vision::PoseOptions::Method::kCornerP4P, false},
    {"all_dots", vision::PoseOptions::Method::kAllDots, false},
    {"all_dots_bias", vision::PoseOptions::Method::kAllDots, true},
};

class Study {
 public:
  explicit Study(const StudyOptions& o)
      : opt_(o),
        rig_(opt_.rig_path.empty() ? sim::load_default_rig() : sim::load_rig(opt_.rig_path)),
        work_dir_(opt_.work_dir, opt_.keep_images),
        work_(work_dir_.path()) {}

  json run() {
    json result;
    // A rig that is not physically sensible is studied anyway, with its problems in the result.
    result["rig_problems"] = sim::check_rig(rig_);
    result["experiment"] = opt_.experiment;
    result["seeds"] = opt_.seeds;
    result["first_seed"] = opt_.first_seed;
    result["rig"] = rig_.name;
    result["calib_step_deg"] = opt_.calib_step_deg;
    result["harmonic_bound_deg"] = opt_.harmonic_bound_deg;
    result["max_point_sigma_mm"] = opt_.max_point_sigma_mm;
    result["repeatability_override_deg"] =
        opt_.repeatability_deg >= 0 ? json(opt_.repeatability_deg) : json(nullptr);
    json failures = json::array();
    json per_seed = json::array();
    for (int s = 0; s < opt_.seeds; ++s) {
      const uint64_t seed = opt_.first_seed + static_cast<uint64_t>(s);
      const std::string dir = work_ + "/seed-" + std::to_string(seed);
      try {
        per_seed.push_back(run_seed(seed, s, dir));
      } catch (const Error& e) {
        failures.push_back({{"seed", seed}, {"error", e.what()}});
      }
      if (!opt_.keep_images) {
        std::error_code ec;
        fs::remove_all(dir, ec);
      }
    }
    result["failed_seeds"] = failures;
    result["per_seed"] = per_seed;
    if (opt_.experiment == "T1") {
      result["methods"] = t1_summary();
    } else {
      result["methods"] = summary("paper", "corners", "bundle", "all_dots_bias");
      result["ablation"] = ablation();
    }
    return result;
  }

 private:
  void report(const std::string& what, int s) {
    if (opt_.progress) opt_.progress(what, s, opt_.seeds);
  }

  std::string render(const std::string& experiment, uint64_t seed, const std::string& dir, int s) {
    return detail::render_sequence(rig_, experiment, seed, opt_.calib_step_deg, dir, opt_.threads,
                                   [&](const std::string& what) { report(what, s); });
  }

  // paper, bundle (outside-in), bundle_inside (the calib-inside run, no aux cameras) and
  // bundle_joint (both runs in one adjustment); each may be refused, with its reason.
  detail::MethodCalibrations calibrate(uint64_t seed, const std::string& dir, int s) {
    const std::string outside = render("calib-outside", seed, dir, s);
    const std::string inside = render("calib-inside", seed, dir, s);
    detail::MethodCalibrations c = detail::calibrate_all(
        outside, inside, detail::bundle_options(opt_), [&](const std::string& w) { report(w, s); });
    for (const auto& [name, why] : c.refused) ++refused_[name];
    return c;
  }

  json run_seed(uint64_t seed, int s, const std::string& dir) {
    const detail::MethodCalibrations cal = calibrate(seed, dir, s);
    json seed_json = {{"seed", seed}, {"refused", cal.refused}};
    if (opt_.experiment == "T1") {
      seed_json.update(score_t1(cal));
      return seed_json;
    }
    const std::string seq_dir = render(opt_.experiment, seed, dir, s);
    const io::Sequence seq = io::read_sequence(seq_dir);
    for (const auto& [cal_name, calibration] : cal.accepted) {
      const Calibration* cal_ptr = &calibration;
      for (const PoseVariant& v : kPoseVariants) {
        report(std::string("measure ") + cal_name + "/" + v.name, s);
        MeasureSequenceOptions mo;
        mo.csv_path = seq_dir + "/points-" + cal_name + "-" + v.name + ".csv";
        mo.detect.pose.method = v.method;
        mo.detect.pose.bias_correction = v.bias_correction;
        mo.frame.max_sigma_m = opt_.max_point_sigma_mm * 1e-3;
        const std::vector<MeasuredRow> rows = measure_sequence(*cal_ptr, seq_dir, mo);
        json detail = score_sequence(opt_.experiment, seq, rows, &scores_[cal_name + "/" + v.name]);
        if ((cal_name == "paper" && std::string(v.name) == "corners") ||
            (cal_name != "paper" && std::string(v.name) == "all_dots_bias")) {
          seed_json[cal_name] = detail;
        }
      }
    }
    return seed_json;
  }

  json summary(const std::string& paper_cal, const std::string& paper_pose,
               const std::string& ours_cal, const std::string& ours_pose) {
    const bool v7 = opt_.experiment == "V7";
    json out = {{"paper", method_json(scores_[paper_cal + "/" + paper_pose], false, v7)},
                {"bundle", method_json(scores_[ours_cal + "/" + ours_pose], true, v7)},
                {"bundle_inside", method_json(scores_["bundle_inside/" + ours_pose], true, v7)},
                {"bundle_joint", method_json(scores_["bundle_joint/" + ours_pose], true, v7)}};
    for (auto& [name, m] : out.items()) m["refused_seeds"] = refused_[name];
    // The seed's method states no calibration uncertainty: every face refuses to measure with it
    // (calibration_refusal); its points are a comparison, not measurements a user could get.
    Calibration paper;
    paper.provenance.method = "paper";
    json& p = out["paper"];
    p["refused_for_measuring"] = calibration_refusal(paper);
    p["silent_if_used"] = p["silent_failures"];
    p["silent_failures"] = 0;
    return out;
  }

  json ablation() {
    json a = json::object();
    for (const auto& [key, m] : scores_) a[key] = method_json(m, true, opt_.experiment == "V7");
    return a;
  }

  // --- T1 ---------------------------------------------------------------------------------

  struct T1Score {
    std::array<std::vector<double>, 6> axis;  // direction [deg], position, transfer [mm] per axis
    std::vector<double> encoder_err_deg, encoder_err_over_sigma;
    int n = 0;
  };

  // Largest |E_est − E_true| over the full turn and its ratio to the σ the covariance gives there.
  static void encoder_figures(const Calibration& c, const TwoAxisModel& truth, double* err_deg,
                              double* over_sigma) {
    *err_deg = 0;
    *over_sigma = 0;
    for (int k = 0; k < 2; ++k) {
      const EncoderModel& est = k == 0 ? c.model.encoder1 : c.model.encoder2;
      const EncoderModel& tru = k == 0 ? truth.encoder1 : truth.encoder2;
      const Eigen::Matrix<double, 5, 5> cov = c.covariance.block<5, 5>(8 + 5 * k, 8 + 5 * k);
      for (int i = 0; i <= 720; ++i) {
        const double r = -kPi + 2 * kPi * i / 720.0;
        const double e = std::abs(est.true_from_reading(r) - tru.true_from_reading(r));
        Eigen::Matrix<double, 5, 1> j;
        j << r, std::sin(r), std::cos(r) - 1, std::sin(2 * r), std::cos(2 * r) - 1;
        const double sigma = std::sqrt(std::max(0.0, j.dot(cov * j)));
        if (e * 180 / kPi > *err_deg) {
          *err_deg = e * 180 / kPi;
          *over_sigma = sigma > 0 ? e / sigma : std::numeric_limits<double>::infinity();
        }
      }
    }
  }

  json score_t1(const detail::MethodCalibrations& cal) {
    json j = json::object();
    auto one = [&](const char* name, const Calibration& c, bool encoder) {
      T1Score& t = t1_[name];
      const omni::AxisErrors e1 = omni::axis_errors(c.model.axis1, rig_.stage.axis1);
      const omni::AxisErrors e2 = omni::axis_errors(c.model.axis2, rig_.stage.axis2);
      const double v[6] = {e1.direction_err_deg, e1.position_err_mm, e1.transfer_err_mm,
                           e2.direction_err_deg, e2.position_err_mm, e2.transfer_err_mm};
      for (int i = 0; i < 6; ++i) t.axis[i].push_back(v[i]);
      json m = {{"axis1_dir_err_deg", v[0]},     {"axis1_pos_err_mm", v[1]},
                {"axis1_transfer_err_mm", v[2]}, {"axis2_dir_err_deg", v[3]},
                {"axis2_pos_err_mm", v[4]},      {"axis2_transfer_err_mm", v[5]}};
      if (encoder) {
        double err = 0, ratio = 0;
        encoder_figures(c, rig_.stage, &err, &ratio);
        t.encoder_err_deg.push_back(err);
        t.encoder_err_over_sigma.push_back(ratio);
        m["encoder_model_err_deg"] = err;
        m["encoder_model_err_over_sigma"] = ratio;
      }
      ++t.n;
      j[name] = m;
    };
    for (const auto& [name, c] : cal.accepted) {
      one(name == "bundle" ? "bundle_outside" : name.c_str(), c, name != "paper");
    }
    return j;
  }

  json t1_summary() {
    static const char* keys[6] = {"axis1_dir_err_deg", "axis1_pos_err_mm", "axis1_transfer_err_mm",
                                  "axis2_dir_err_deg", "axis2_pos_err_mm", "axis2_transfer_err_mm"};
    json out = json::object();
    for (const auto& [name, t] : t1_) {
      json m = {{"seeds", t.n}};
      for (int i = 0; i < 6; ++i) {
        double sum = 0;
        for (double x : t.axis[i]) sum += x;
        m[keys[i]] = t.axis[i].empty() ? 0.0 : sum / t.axis[i].size();
      }
      if (!t.encoder_err_deg.empty()) {
        double s = 0, worst_ratio = 0;
        for (double e : t.encoder_err_deg) s += e;
        for (double r : t.encoder_err_over_sigma) worst_ratio = std::max(worst_ratio, r);
        m["encoder_model_err_deg"] = s / t.encoder_err_deg.size();
        m["encoder_model_err_over_sigma_max"] = worst_ratio;
      }
      out[name] = m;
    }
    return out;
  }

  StudyOptions opt_;
  sim::Rig rig_;
  detail::WorkDir work_dir_;
  std::string work_;
  std::map<std::string, MethodScore> scores_;
  std::map<std::string, int> refused_;  // method -> seeds whose calibration it refused
  std::map<std::string, T1Score> t1_;
};

}  // namespace

void StudyOptions::check() const {
  if (experiment != "T1" && experiment != "T2" && experiment != "R29" && experiment != "V7" &&
      experiment != "RANDOM") {
    throw InvalidArgument("study: experiment must be T1, T2, R29, V7 or RANDOM, got \"" +
                          experiment + "\"");
  }
  if (experiment == "RANDOM" && !rig_path.empty()) {
    throw InvalidArgument("study: RANDOM draws its own rigs; it takes no rig file");
  }
  if (seeds < 1)
    throw InvalidArgument("study: seeds must be at least 1, got " + std::to_string(seeds));
  if (!(calib_step_deg > 0) || calib_step_deg > 10) {
    throw InvalidArgument("study: calib_step_deg must be in (0, 10], got " +
                          std::to_string(calib_step_deg));
  }
  if (threads < 1) throw InvalidArgument("study: threads must be at least 1");
  if (measure_repeats < 1 || measure_repeats > 100) {
    throw InvalidArgument("study: measure_repeats must be in [1, 100], got " +
                          std::to_string(measure_repeats));
  }
  if (calibration_repeats < 1 || calibration_repeats > measure_repeats) {
    throw InvalidArgument("study: calibration_repeats must be in [1, measure_repeats = " +
                          std::to_string(measure_repeats) + "], got " +
                          std::to_string(calibration_repeats));
  }
  if (!(nees_spread_target >= 0) || !std::isfinite(nees_spread_target)) {
    throw InvalidArgument("study: nees_spread_target must be finite and >= 0 (0: off)");
  }
  if (nees_spread_target > 0 && experiment != "RANDOM") {
    throw InvalidArgument("study: nees_spread_target is for RANDOM only");
  }
  if (nees_spread_target > 0 &&
      (max_calibration_repeats < calibration_repeats || max_calibration_repeats > 100)) {
    throw InvalidArgument("study: max_calibration_repeats must be in [calibration_repeats = " +
                          std::to_string(calibration_repeats) + ", 100], got " +
                          std::to_string(max_calibration_repeats));
  }
  if (points_per_test < 0 || points_per_test > 10000) {
    throw InvalidArgument("study: points_per_test must be in [0, 10000], got " +
                          std::to_string(points_per_test));
  }
  if (!checkpoint_dir.empty() && experiment != "RANDOM") {
    throw InvalidArgument("study: a checkpoint folder is for RANDOM only");
  }
  if (points_per_test != 0 && experiment != "RANDOM") {
    throw InvalidArgument("study: points_per_test is for RANDOM only (use --seeds)");
  }
  if (measure_repeats != 1 && experiment != "RANDOM") {
    throw InvalidArgument("study: measure_repeats is for RANDOM only (use --seeds)");
  }
  if (!std::isfinite(repeatability_deg) || repeatability_deg > 1.0) {
    throw InvalidArgument("study: repeatability_deg must be < 0 (none) or in [0, 1] deg");
  }
  if (!(max_point_sigma_mm >= 0) || !std::isfinite(max_point_sigma_mm)) {
    throw InvalidArgument("study: max_point_sigma_mm must be finite and >= 0");
  }
  if (!(harmonic_bound_deg >= 0) || harmonic_bound_deg > 1.0) {
    throw InvalidArgument("study: harmonic_bound_deg must be in [0, 1] deg");
  }
}

json run_study(const StudyOptions& options) {
  options.check();
  if (options.experiment == "RANDOM") return detail::run_random_study(options);
  Study study(options);
  return study.run();
}

}  // namespace omni::study
