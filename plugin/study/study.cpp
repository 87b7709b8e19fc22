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
#include "plugin/study/scoring.hpp"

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

struct SeedCalibrations {
  Calibration paper;
  Calibration bundle;                        // outside-in
  std::optional<Calibration> bundle_inside;  // from the calib-inside run (no aux cameras)
  std::optional<Calibration> bundle_joint;   // both runs in one adjustment
};

// What a study accumulates for one (calibration, pose) pair over all seeds.
struct MethodScore {
  ErrorStats distance;  // the experiment's distance errors
  ErrorStats xyz;       // per-coordinate errors of absolute points (R29's per-position figures)
  NeesStats nees;       // absolute points against their Σ_p
  std::vector<double> lengths_m, dl_m;  // V7
};

class Study {
 public:
  explicit Study(const StudyOptions& o) : opt_(o) {
    rig_ = opt_.rig_path.empty() ? sim::load_default_rig() : sim::load_rig(opt_.rig_path);
    if (opt_.work_dir.empty()) {
      std::string tmpl = (fs::temp_directory_path() / "omnimeter-study-XXXXXX").string();
      if (::mkdtemp(tmpl.data()) == nullptr) throw Error("study: cannot create a temporary folder");
      work_ = tmpl;
      remove_work_ = !opt_.keep_images;
    } else {
      work_ = opt_.work_dir;
      fs::create_directories(work_);
    }
  }
  ~Study() {
    std::error_code ec;
    if (remove_work_) fs::remove_all(work_, ec);
  }

  json run() {
    json result;
    result["experiment"] = opt_.experiment;
    result["seeds"] = opt_.seeds;
    result["first_seed"] = opt_.first_seed;
    result["rig"] = rig_.name;
    result["calib_step_deg"] = opt_.calib_step_deg;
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
    sim::RunOptions ro;
    ro.plan.experiment = experiment;
    ro.plan.seed = seed;
    ro.plan.step_deg = opt_.calib_step_deg;
    ro.out_dir = dir + "/" + experiment;
    ro.threads = opt_.threads;
    ro.progress = [&](size_t done, size_t total) {
      if (done % 16 == 0 || done == total) {
        report("render " + experiment + " " + std::to_string(done) + "/" + std::to_string(total),
               s);
      }
    };
    sim::run_experiment(rig_, ro);
    return ro.out_dir;
  }

  SeedCalibrations calibrate(uint64_t seed, const std::string& dir, int s) {
    SeedCalibrations c;
    const std::string outside = render("calib-outside", seed, dir, s);
    report("detect calib-outside", s);
    const OutsideInData data = outside_in_from_sequence(outside, rig_.board);
    report("calibrate paper", s);
    c.paper = calibrate_paper(data);
    report("calibrate bundle", s);
    c.bundle = calibrate_bundle_outside_in(data);
    {
      const std::string inside = render("calib-inside", seed, dir, s);
      report("calibrate bundle inside-out", s);
      const InsideOutData d2 = inside_out_from_sequence(inside);
      c.bundle_inside = calibrate_bundle_inside_out(d2);
      report("calibrate bundle joint", s);
      c.bundle_joint = calibrate_bundle_joint(data, d2);
    }
    return c;
  }

  json run_seed(uint64_t seed, int s, const std::string& dir) {
    const SeedCalibrations cal = calibrate(seed, dir, s);
    if (opt_.experiment == "T1") return score_t1(seed, cal);
    const std::string seq_dir = render(opt_.experiment, seed, dir, s);
    const io::Sequence seq = io::read_sequence(seq_dir);
    json seed_json = {{"seed", seed}};
    for (const auto& [cal_name, cal_ptr] :
         {std::pair<const char*, const Calibration*>{"paper", &cal.paper},
          {"bundle", &cal.bundle},
          {"bundle_inside", &*cal.bundle_inside},
          {"bundle_joint", &*cal.bundle_joint}}) {
      for (const PoseVariant& v : kPoseVariants) {
        report(std::string("measure ") + cal_name + "/" + v.name, s);
        MeasureSequenceOptions mo;
        mo.csv_path = seq_dir + "/points-" + cal_name + "-" + v.name + ".csv";
        mo.detect.pose.method = v.method;
        mo.detect.pose.bias_correction = v.bias_correction;
        const std::vector<MeasuredRow> rows = measure_sequence(*cal_ptr, seq_dir, mo);
        json detail = score(seq, rows, &scores_[std::string(cal_name) + "/" + v.name]);
        if ((std::string(cal_name) == "paper" && std::string(v.name) == "corners") ||
            (std::string(cal_name) != "paper" && std::string(v.name) == "all_dots_bias")) {
          seed_json[cal_name] = detail;
        }
      }
    }
    return seed_json;
  }

  // The true reference point of the target in each frame, by frame index.
  static std::map<int64_t, Eigen::Vector3d> truth_points(const io::Sequence& seq) {
    std::map<int64_t, Eigen::Vector3d> out;
    for (const io::SequenceFrame& f : seq.frames) {
      if (!f.truth) continue;
      for (const io::ObjectTruth& o : f.truth->objects) {
        if (o.name == "target") out[f.index] = o.reference_point_in_ref_m;
      }
    }
    return out;
  }

  // Scores one measured sequence; returns the per-seed detail (distances in mm).
  json score(const io::Sequence& seq, const std::vector<MeasuredRow>& rows, MethodScore* ms) {
    const std::map<int64_t, Eigen::Vector3d> truth = truth_points(seq);
    struct Pt {
      Eigen::Vector3d measured, truth;
      const MeasuredPoint* point;
      std::string tag;
    };
    std::vector<std::optional<Pt>> pts;
    for (const MeasuredRow& r : rows) {
      const auto t = truth.find(r.point.frame_id);
      if (!r.point.ok() || t == truth.end()) {
        pts.emplace_back();
        continue;
      }
      pts.push_back(Pt{r.point.p_in_ref, t->second, &r.point, r.tag});
      const Eigen::Vector3d e = r.point.p_in_ref - t->second;
      ms->nees.add(e, r.point.covariance_m2);
      for (int k = 0; k < 3; ++k) ms->xyz.add(e[k]);
    }
    json detail = {{"failed_frames", 0}};
    int failed = 0;
    for (const auto& p : pts) failed += p ? 0 : 1;
    detail["failed_frames"] = failed;
    auto add_distance = [&](const Pt& a, const Pt& b, json* list) {
      const double d_true = (b.truth - a.truth).norm();
      const double d_meas = (b.measured - a.measured).norm();
      ms->distance.add(d_meas - d_true);
      ms->lengths_m.push_back(d_true);
      ms->dl_m.push_back(d_meas - d_true);
      list->push_back({{"true_mm", d_true * 1e3},
                       {"measured_mm", d_meas * 1e3},
                       {"error_mm", (d_meas - d_true) * 1e3}});
    };
    json distances = json::array();
    if (opt_.experiment == "T2") {
      // Distances from the first rail position (the seed's Table 2).
      if (!pts.empty() && pts.front()) {
        for (size_t k = 1; k < pts.size(); ++k) {
          if (pts[k]) add_distance(*pts.front(), *pts[k], &distances);
        }
      }
    } else if (opt_.experiment == "R29") {
      for (size_t k = 0; k + 1 < pts.size(); ++k) {
        if (pts[k] && pts[k + 1]) add_distance(*pts[k], *pts[k + 1], &distances);
      }
    } else if (opt_.experiment == "V7") {
      // Frames come in pairs: "... end1" then "... end2" of the same length.
      std::map<std::string, const Pt*> first_end;
      for (const auto& p : pts) {
        if (!p) continue;
        const std::string stem = p->tag.substr(0, p->tag.rfind(" end"));
        if (p->tag.size() >= 4 && p->tag.compare(p->tag.size() - 4, 4, "end1") == 0) {
          first_end[stem] = &*p;
        } else if (first_end.count(stem)) {
          add_distance(*first_end[stem], *p, &distances);
        }
      }
    }
    detail["distances"] = distances;
    return detail;
  }

  static json method_json(const MethodScore& m, bool with_uncertainty, bool v7) {
    json j = {{"mean_abs_err_mm", m.distance.mean_abs_mm()},
              {"max_abs_err_mm", m.distance.max_abs_mm()},
              {"rms_err_mm", m.distance.rms_mm()},
              {"points", m.distance.size()},
              {"xyz_rms_err_mm", m.xyz.rms_mm()},
              {"xyz_max_abs_err_mm", m.xyz.max_abs_mm()}};
    if (with_uncertainty) {
      j["coverage95"] = m.nees.coverage95();
      j["nees_mean"] = m.nees.mean();
      j["rms_over_predicted_sigma"] = m.nees.rms_ratio();
      j["uncertainty_points"] = m.nees.size();
    }
    if (v7) {
      const LengthLine line = fit_length_line(m.lengths_m, m.dl_m);
      j["max_abs_dl_mm"] = m.distance.max_abs_mm();
      j["A_mm"] = line.a_mm;
      j["K"] = std::isfinite(line.k) ? json(line.k) : json(nullptr);
    }
    return j;
  }

  json summary(const std::string& paper_cal, const std::string& paper_pose,
               const std::string& ours_cal, const std::string& ours_pose) {
    const bool v7 = opt_.experiment == "V7";
    return {{"paper", method_json(scores_[paper_cal + "/" + paper_pose], false, v7)},
            {"bundle", method_json(scores_[ours_cal + "/" + ours_pose], true, v7)},
            {"bundle_inside", method_json(scores_["bundle_inside/" + ours_pose], true, v7)},
            {"bundle_joint", method_json(scores_["bundle_joint/" + ours_pose], true, v7)}};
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

  json score_t1(uint64_t seed, const SeedCalibrations& cal) {
    json j = {{"seed", seed}};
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
    one("paper", cal.paper, false);
    one("bundle_outside", cal.bundle, true);
    if (cal.bundle_inside) one("bundle_inside", *cal.bundle_inside, true);
    if (cal.bundle_joint) one("bundle_joint", *cal.bundle_joint, true);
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
  std::string work_;
  bool remove_work_ = false;
  std::map<std::string, MethodScore> scores_;
  std::map<std::string, T1Score> t1_;
};

}  // namespace

void StudyOptions::check() const {
  if (experiment != "T1" && experiment != "T2" && experiment != "R29" && experiment != "V7") {
    throw InvalidArgument("study: experiment must be T1, T2, R29 or V7, got \"" + experiment +
                          "\"");
  }
  if (seeds < 1)
    throw InvalidArgument("study: seeds must be at least 1, got " + std::to_string(seeds));
  if (!(calib_step_deg > 0) || calib_step_deg > 10) {
    throw InvalidArgument("study: calib_step_deg must be in (0, 10], got " +
                          std::to_string(calib_step_deg));
  }
  if (threads < 1) throw InvalidArgument("study: threads must be at least 1");
}

json run_study(const StudyOptions& options) {
  options.check();
  Study study(options);
  return study.run();
}

}  // namespace omni::study
