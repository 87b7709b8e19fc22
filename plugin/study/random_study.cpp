// `omnimeter study RANDOM --rigs N`: the study over random rigs (issue 11, docs/accuracy.md
// "Random rigs"). Per rig (core/sim/random_rig.hpp, seed S): render calib-outside, calib-inside,
// T2 and R29 with noise seed S; calibrate with every method (each may refuse, with its reason);
// measure T2 and R29 with every accepted calibration; score against the truth: NEES, coverage95,
// mean and max distance errors, and the silent failures (scoring.hpp: a point more than 5σ or
// 1 mm off, or a distance more than 1 mm off, from a calibration that was not refused).
#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <tuple>

#include "core/common/error.hpp"
#include "core/io/sequence.hpp"
#include "core/measure/sequence_measurement.hpp"
#include "core/sim/experiment_plan.hpp"
#include "core/sim/random_rig.hpp"
#include "plugin/study/scoring.hpp"
#include "plugin/study/study_detail.hpp"

namespace omni::study::detail {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr double kDeg = M_PI / 180.0;
// Noise seeds of the measurement repetitions: rig seed + k · this (k ≥ 1), far from other rigs'.
constexpr uint64_t kRepeatSeedStep = 1000003;
// The most repetitions of one test per rig (StudyOptions::points_per_test).
constexpr int kMaxRepeats = 100;

// Quantile of χ²(k) (Wilson–Hilferty; within 1 % for k ≥ 10) at the standard normal quantile z.
double chi2_quantile(double k, double z) {
  const double a = 2.0 / (9.0 * k);
  return k * std::pow(1.0 - a + z * std::sqrt(a), 3);
}

// One rig's points are consistent with their Σ: the sum of eᵀΣ⁻¹e over n points lies in the
// two-sided 99 % interval of χ²(3n). (Issue 11's bounds, NEES 3 ± 0.6 and coverage95
// 0.90–0.98, cannot be met reliably by 10 points: their NEES mean scatters by ±0.8 (1σ) and
// their coverage is a multiple of 0.1; they are judged on all accepted rigs' points together.)
bool consistent(const MethodScore& m) {
  const double n = static_cast<double>(m.nees.size());
  if (n < 1) return false;
  const double sum = m.nees.mean() * n;
  return sum >= chi2_quantile(3 * n, -2.5758) && sum <= chi2_quantile(3 * n, 2.5758);
}

// Issue 11's acceptance on pooled points: NEES within 3 ± 0.6 and coverage95 within 0.90–0.98.
bool honest(const MethodScore& m) {
  const double nees = m.nees.mean(), cov = m.nees.coverage95();
  return m.nees.size() > 0 && std::abs(nees - 3.0) <= 0.6 && cov >= 0.90 && cov <= 0.98;
}

// The sampling σ of a rig's NEES mean and coverage95 were its n points independent: NEES
// √(6/n) (χ²(3) has variance 6), coverage √(p(1−p)/n) at p = 0.95. Points of one calibration
// share its error, so the true spread is larger (docs/accuracy.md "Random rigs").
void add_sampling(const MethodScore& m, json* j) {
  const double n = static_cast<double>(m.nees.size());
  (*j)["nees_sampling_sigma"] = n > 0 ? json(std::sqrt(6.0 / n)) : json(nullptr);
  (*j)["coverage95_sampling_sigma"] = n > 0 ? json(std::sqrt(0.95 * 0.05 / n)) : json(nullptr);
  (*j)["within_bounds"] = honest(m);
}

// What kind of rig it is, for reading the table (true values: the study knows the truth).
json rig_summary(const sim::Rig& rig, uint64_t seed) {
  auto offset_mm = [](const AxisLine& a) {
    return 1e3 * (a.point - a.point.dot(a.direction) * a.direction).norm();
  };
  double harmonic = 0;
  for (const EncoderModel* e : {&rig.stage.encoder1, &rig.stage.encoder2}) {
    for (double a : e->amplitude_rad) harmonic = std::max(harmonic, a / kDeg);
  }
  sim::PlanOptions po;
  po.experiment = "calib-inside";
  po.seed = seed;
  int pair_frames = 0;
  for (const sim::PlannedFrame& f : sim::plan_experiment(rig, po)) {
    int full = 0;
    for (const sim::SceneObject& o : f.objects) full += o.fully_in_view ? 1 : 0;
    pair_frames += full >= 2 ? 1 : 0;
  }
  const camera::Intrinsicsd& k = rig.main.intrinsics;
  return {{"name", rig.name},
          {"main_width_px", rig.main.width_px},
          {"main_height_px", rig.main.height_px},
          {"main_fx_px", k.px},
          {"main_kud", k.kud},
          {"aux_cameras", rig.aux.size()},
          {"static_targets", rig.static_targets.size()},
          {"frames_with_several_targets", pair_frames},
          {"target", std::to_string(rig.target.rows) + "x" + std::to_string(rig.target.cols)},
          {"target_pitch_mm", rig.target.pitch_m * 1e3},
          {"axis1_offset_mm", offset_mm(rig.stage.axis1)},
          {"axis2_offset_mm", offset_mm(rig.stage.axis2)},
          {"max_harmonic_deg", harmonic},
          {"pan_repeatability_deg", rig.pan_noise.sigma_rad / kDeg},
          {"tilt_repeatability_deg", rig.tilt_noise.sigma_rad / kDeg},
          {"noise_grey", rig.formation.noise_sigma_grey},
          {"blur_px", rig.formation.blur_sigma_px}};
}

class RandomStudy {
 public:
  explicit RandomStudy(const StudyOptions& o) : opt_(o), work_(o.work_dir, o.keep_images) {}

  json run() {
    json per_rig = json::array();
    int resumed = 0;
    int above_target = 0;  // rigs whose judged spread is still above the target (at the cap)
    if (!opt_.checkpoint_dir.empty()) fs::create_directories(opt_.checkpoint_dir);
    for (int s = 0; s < opt_.seeds; ++s) {
      const uint64_t seed = opt_.first_seed + static_cast<uint64_t>(s);
      json r = {{"rig_seed", seed}};
      std::map<std::string, MethodScore> pooled;  // "method/test": this rig's points
      const std::string checkpoint =
          opt_.checkpoint_dir.empty()
              ? ""
              : opt_.checkpoint_dir + "/rig-" + std::to_string(seed) + ".json";
      if (!checkpoint.empty() && fs::exists(checkpoint)) {
        report("read " + checkpoint, s);
        read_rig_checkpoint(checkpoint, seed, opt_, &r, &pooled);
        ++resumed;
      } else {
        const std::string dir = work_.path() + "/rig-" + std::to_string(seed);
        bool failed = false;
        try {
          run_rig(seed, s, dir, &r, &pooled);
        } catch (const Error& e) {
          r["error"] = e.what();  // the rig could not be drawn or rendered: no method ran
          failed = true;
        }
        if (!opt_.keep_images) {
          std::error_code ec;
          fs::remove_all(dir, ec);
        }
        // A rig that failed is not kept, so a resumed study tries it again.
        if (!checkpoint.empty() && !failed) write_rig_checkpoint(checkpoint, opt_, r, pooled);
      }
      tally(r);
      if (opt_.nees_spread_target > 0 && r.contains("methods")) {
        // Whether the rig is judged at the spread asked for, or was left above it at the cap.
        bool judged = true, met = true;
        for (double sigma : judged_spreads(r)) {
          judged = judged && std::isfinite(sigma);
          met = met && sigma <= opt_.nees_spread_target;
        }
        r["nees_spread_target_met"] = judged ? json(met) : json(nullptr);
        above_target += judged && !met ? 1 : 0;
      }
      for (const auto& [key, score] : pooled) append_score(score, &all_[key]);
      per_rig.push_back(r);
    }
    // The settings every rig's result depends on, and the study's own.
    json result = checkpoint_settings(opt_);
    result.update(
        json{{"experiment", "RANDOM"},
             {"rigs", opt_.seeds},
             {"first_seed", opt_.first_seed},
             {"rigs_read_from_checkpoint", resumed},
             {"nees_spread_target", opt_.nees_spread_target},
             {"max_calibration_repeats", opt_.nees_spread_target > 0 ? opt_.max_calibration_repeats
                                                                     : opt_.calibration_repeats},
             {"judged_method", kJudgedMethod},
             {"rigs_above_nees_spread_target", above_target},
             {"silent_sigmas", kSilentSigmas},
             {"silent_error_mm", kSilentErrorM * 1e3},
             {"per_rig", per_rig}});
    json methods = json::object();
    for (const char* m : kMethods) {
      const Totals& t = totals_[m];
      json j = {{"accepted", t.accepted},
                {"refused", t.refused},
                {"silent_failures", t.silent},
                {"rigs_consistent_on_both", t.consistent_both},
                {"rigs_consistent_shared_on_both", t.consistent_shared_both},
                {"rigs_within_bounds_on_both", t.within_both}};
      bool pooled_honest = t.accepted > 0;
      for (const char* e : kRandomTests) {
        const MethodScore& all = all_[std::string(m) + "/" + e];
        j[e] = method_json(all, true, false);
        pooled_honest = pooled_honest && honest(all);
      }
      j["honest_on_both"] = pooled_honest;
      methods[m] = j;
    }
    result["methods"] = methods;
    return result;
  }

 private:
  struct Totals {
    int accepted = 0, refused = 0, silent = 0, consistent_both = 0, within_both = 0;
    int consistent_shared_both = 0;
  };

  void report(const std::string& what, int s) {
    if (opt_.progress) opt_.progress(what, s, opt_.seeds);
  }

  // Adds one rig's verdicts (its "methods") to the study's counts per method.
  void tally(const json& r) {
    if (!r.contains("methods")) return;  // the rig failed before any method ran
    for (const auto& [m, j] : r["methods"].items()) {
      Totals& t = totals_[m];
      if (j.value("refused", false)) {
        ++t.refused;
        continue;
      }
      ++t.accepted;
      t.silent += j.value("silent_failures", 0);
      t.consistent_both += j.value("consistent_on_both", false) ? 1 : 0;
      t.consistent_shared_both += j.value("consistent_shared_on_both", false) ? 1 : 0;
      t.within_both += j.value("within_bounds_on_both", false) ? 1 : 0;
    }
  }

  // One rig's calibrations and test repetitions, grown by add_calibrations and add_repeats, and
  // every measurement made with them (each method, test, repetition and calibration once).
  struct RigRuns {
    uint64_t seed = 0;
    int index = 0;  // the rig's place in the study (progress reports)
    sim::Rig rig;
    std::string dir;
    std::vector<MethodCalibrations> cals;
    std::map<std::string, std::vector<io::Sequence>> tests;
    std::map<std::tuple<std::string, std::string, size_t, size_t>, std::vector<MeasuredRow>> rows;
  };

  // A test's points measured with one method: all of them, and grouped by calibration with
  // their Jacobians; the spread of their NEES mean (NaN when the method was refused).
  struct TestScore {
    MethodScore all;
    std::vector<MethodScore> groups;
    double sigma_shared = std::nan("");
  };

  // Calibration c rendered with noise seed S + c·kRepeatSeedStep (c = 0: the rig's seed) in its
  // own folder, removed once calibrated unless the images are kept.
  void add_calibrations(RigRuns* r, int count) {
    auto rep = [&](const std::string& what) { report(what, r->index); };
    for (int c = static_cast<int>(r->cals.size()); c < count; ++c) {
      const uint64_t noise_seed = r->seed + static_cast<uint64_t>(c) * kRepeatSeedStep;
      const std::string cal_dir = c == 0 ? r->dir : r->dir + "/calibration-" + std::to_string(c);
      const std::string outside = render_sequence(r->rig, "calib-outside", noise_seed,
                                                  opt_.calib_step_deg, cal_dir, opt_.threads, rep);
      const std::string inside = render_sequence(r->rig, "calib-inside", noise_seed,
                                                 opt_.calib_step_deg, cal_dir, opt_.threads, rep);
      r->cals.push_back(calibrate_all(outside, inside, bundle_options(opt_), rep));
      if (c > 0 && !opt_.keep_images) {
        std::error_code ec;
        fs::remove_all(cal_dir, ec);
      }
    }
  }

  // Each test rendered at least measure_repeats times and once per calibration, and more until
  // it has points_per_test frames with a true point (other image and reading noise, the same
  // rig): repetition 0 with the rig's seed, repetition k with seed + k·kRepeatSeedStep.
  void add_repeats(RigRuns* r) {
    auto rep = [&](const std::string& what) { report(what, r->index); };
    const size_t least = std::max<size_t>(opt_.measure_repeats, r->cals.size());
    for (const char* e : kRandomTests) {
      std::vector<io::Sequence>& runs = r->tests[e];
      size_t points = 0;
      for (const io::Sequence& seq : runs)
        for (const io::SequenceFrame& f : seq.frames) points += f.truth ? 1 : 0;
      for (size_t k = runs.size();
           k < kMaxRepeats && (k < least || points < static_cast<size_t>(opt_.points_per_test));
           ++k) {
        const uint64_t noise_seed = r->seed + static_cast<uint64_t>(k) * kRepeatSeedStep;
        const std::string rep_dir = k == 0 ? r->dir : r->dir + "/repeat-" + std::to_string(k);
        runs.push_back(io::read_sequence(render_sequence(r->rig, e, noise_seed, opt_.calib_step_deg,
                                                         rep_dir, opt_.threads, rep)));
        for (const io::SequenceFrame& f : runs.back().frames) points += f.truth ? 1 : 0;
      }
    }
  }

  // The first reason a method was refused for, over the rig's calibrations ("" = accepted by
  // every one), and how many refused it.
  static std::string refusal(const RigRuns& r, const std::string& m, int* refused) {
    std::string reason;
    *refused = 0;
    for (size_t c = 0; c < r.cals.size(); ++c) {
      const auto it = r.cals[c].refused.find(m);
      if (it == r.cals[c].refused.end()) continue;
      if ((*refused)++ == 0) {
        reason = c == 0 ? it->second
                        : fmt::format("calibration {} of {} (noise seed {}): {}", c + 1,
                                      r.cals.size(), r.seed + c * kRepeatSeedStep, it->second);
      }
    }
    return reason;
  }

  // Test e measured with method m (not refused): repetition k with calibration k mod C.
  TestScore score_test(RigRuns* r, const std::string& m, const std::string& e) {
    report("measure " + e + " " + m, r->index);
    TestScore t;
    const size_t n_cal = r->cals.size();
    t.groups.resize(n_cal);
    const std::vector<io::Sequence>& runs = r->tests.at(e);
    for (size_t k = 0; k < runs.size(); ++k) {
      const io::Sequence& seq = runs[k];
      const size_t c = k % n_cal;
      const Calibration& calibration = r->cals[c].accepted.at(m);
      auto [it, measure] = r->rows.try_emplace({m, e, k, c});
      std::vector<MeasuredRow>& rows = it->second;
      if (measure) {
        MeasureSequenceOptions mo;
        mo.csv_path = seq.dir + "/points-" + m + ".csv";
        mo.frame.max_sigma_m = opt_.max_point_sigma_mm * 1e-3;
        if (m == "paper") {
          mo.detect.pose.method = vision::PoseOptions::Method::kCornerP4P;
          mo.detect.pose.bias_correction = false;
        }
        rows = measure_sequence(calibration, seq.dir, mo);
      }
      score_sequence(e, seq, rows, &t.all);
      score_sequence(e, seq, rows, &t.groups[c], &calibration);
    }
    std::vector<const Calibration::Covariance*> covariances;
    for (const MethodCalibrations& c : r->cals) covariances.push_back(&c.accepted.at(m).covariance);
    t.sigma_shared = nees_mean_sigma_shared(t.groups, covariances);
    return t;
  }

  void run_rig(uint64_t seed, int s, const std::string& dir, json* out,
               std::map<std::string, MethodScore>* pooled) {
    report("draw rig", s);
    RigRuns runs;
    runs.seed = seed;
    runs.index = s;
    runs.dir = dir;
    runs.rig = sim::random_rig(seed);
    fs::create_directories(dir);
    sim::save_rig_with_target(runs.rig, dir + "/rig.json");
    (*out)["rig"] = rig_summary(runs.rig, seed);

    // Calibrations added until the judged method's NEES mean is known well enough
    // (StudyOptions::nees_spread_target), each step recorded.
    int count = opt_.calibration_repeats;
    json steps = json::array();
    for (;;) {
      add_calibrations(&runs, count);
      add_repeats(&runs);
      if (!(opt_.nees_spread_target > 0)) break;
      int refused = 0;
      refusal(runs, kJudgedMethod, &refused);
      std::vector<double> sigma;
      json step = {{"calibrations", count}};
      for (const char* e : kRandomTests) {
        sigma.push_back(refused > 0 ? std::nan("")
                                    : score_test(&runs, kJudgedMethod, e).sigma_shared);
        step[std::string(e) + "_nees_sampling_sigma_shared"] =
            std::isfinite(sigma.back()) ? json(sigma.back()) : json(nullptr);
      }
      steps.push_back(step);
      const int next =
          calibrations_needed(count, sigma, opt_.nees_spread_target, opt_.max_calibration_repeats);
      if (next == count) break;
      count = next;
    }
    (*out)["calibration_repeats"] = count;
    if (opt_.nees_spread_target > 0) (*out)["calibration_steps"] = steps;

    const MethodCalibrations& cal = runs.cals.front();
    (*out)["detection"] = {{"outside_frames_used", cal.outside_report.frames_used},
                           {"outside_frames_skipped", cal.outside_report.skipped.size()},
                           {"inside_frames_used", cal.inside_report.frames_used},
                           {"inside_skipped", cal.inside_report.skipped.size()},
                           {"inside_association", cal.inside_report.association}};
    json repeats = json::object();
    for (const char* e : kRandomTests) repeats[e] = runs.tests[e].size();
    (*out)["measure_repeats"] = repeats;

    json methods = json::object();
    for (const char* m : kMethods) {
      json j;
      // A method is refused on the rig when any of its calibrations is; the first reason given.
      int refused = 0;
      const std::string reason = refusal(runs, m, &refused);
      if (refused > 0) {
        j = {{"refused", true}, {"reason", reason}};
        if (runs.cals.size() > 1) j["calibrations_refused"] = refused;
        methods[m] = j;
        continue;
      }
      const auto it = cal.accepted.find(m);
      j["refused"] = false;
      // What the bundle learnt of the noise, beside the rig's truth ("rig": *_repeatability_deg).
      const NoiseEstimates& nz = it->second.noise;
      if (nz.pan.estimated || nz.tilt.estimated) {
        j["noise"] = {{"pan_repeatability_deg", nz.pan.sigma * 180.0 / M_PI},
                      {"pan_repeatability_sigma_deg", nz.pan.sigma_of_sigma * 180.0 / M_PI},
                      {"tilt_repeatability_deg", nz.tilt.sigma * 180.0 / M_PI},
                      {"tilt_repeatability_sigma_deg", nz.tilt.sigma_of_sigma * 180.0 / M_PI}};
        for (const VarianceEstimate& v : nz.pixel) j["noise"]["pixel_sigma_px"][v.name] = v.sigma;
      }
      int silent = 0;
      bool consistent_both = true;
      bool consistent_shared_both = true;
      bool within_both = true;
      for (const char* e : kRandomTests) {
        const TestScore t = score_test(&runs, m, e);
        append_score(t.all, &(*pooled)[std::string(m) + "/" + e]);
        const MethodScore& one = t.all;
        j[e] = method_json(one, true, false);
        j[e]["nees_consistent_99"] = consistent(one);
        add_sampling(one, &j[e]);
        // The NEES mean's spread with the shared calibration error, and whether this rig's NEES
        // lies within its two-sided 99 % (normal approximation) of 3.
        const double shared = t.sigma_shared;
        j[e]["nees_sampling_sigma_shared"] = std::isfinite(shared) ? json(shared) : json(nullptr);
        if (t.groups.size() > 1) {
          // Per calibration, so one calibration worse than its covariance shows by itself.
          json per = json::array();
          for (size_t c = 0; c < t.groups.size(); ++c) {
            per.push_back(
                {{"points", t.groups[c].nees.size()},
                 {"nees_mean", t.groups[c].nees.mean()},
                 {"nees_sampling_sigma_shared",
                  nees_mean_sigma_shared(t.groups[c], runs.cals[c].accepted.at(m).covariance)}});
          }
          j[e]["per_calibration"] = per;
        }
        j[e]["nees_consistent_shared_99"] =
            std::isfinite(shared) && std::abs(one.nees.mean() - 3.0) <= 2.5758 * shared;
        consistent_shared_both =
            consistent_shared_both && j[e]["nees_consistent_shared_99"].get<bool>();
        silent += one.silent_failures;
        consistent_both = consistent_both && consistent(one);
        within_both = within_both && honest(one);
      }
      // The seed's method states no calibration uncertainty: every face refuses to measure with
      // it (calibration_refusal), so its points are a comparison, never reported as measured.
      const std::string refusal_text = calibration_refusal(it->second);
      if (!refusal_text.empty()) {
        j["refused_for_measuring"] = refusal_text;
        j["silent_if_used"] = silent;
        silent = 0;
      }
      j["silent_failures"] = silent;
      j["consistent_on_both"] = consistent_both;
      j["consistent_shared_on_both"] = consistent_shared_both;
      j["within_bounds_on_both"] = within_both;
      methods[m] = j;
    }
    (*out)["methods"] = methods;
  }

  StudyOptions opt_;
  WorkDir work_;
  std::map<std::string, Totals> totals_;
  std::map<std::string, MethodScore> all_;  // "method/test" over all rigs
};

}  // namespace

json run_random_study(const StudyOptions& options) { return RandomStudy(options).run(); }

}  // namespace omni::study::detail
