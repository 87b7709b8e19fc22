#include "plugin/study/scoring.hpp"

#include "core/common/error.hpp"
#include "core/measure/point_measurement.hpp"
#include "core/measure/point_score.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <optional>

namespace omni::study {
double ErrorStats::mean_abs_mm() const {
  if (errors_m.empty()) return 0;
  double s = 0;
  for (double e : errors_m) s += std::abs(e);
  return 1e3 * s / errors_m.size();
}

double ErrorStats::max_abs_mm() const {
  double m = 0;
  for (double e : errors_m) m = std::max(m, std::abs(e));
  return 1e3 * m;
}

double ErrorStats::rms_mm() const {
  if (errors_m.empty()) return 0;
  double s = 0;
  for (double e : errors_m) s += e * e;
  return 1e3 * std::sqrt(s / errors_m.size());
}

void NeesStats::add(const Eigen::Vector3d& error_m, const Eigen::Matrix3d& covariance_m2) {
  const std::optional<double> n = omni::nees(error_m, covariance_m2);
  if (!n) return;
  nees.push_back(*n);
  predicted_m2.push_back(covariance_m2.trace() / 3.0);
  error_m2.push_back(error_m.squaredNorm() / 3.0);
}

double NeesStats::coverage95() const {
  if (nees.empty()) return 0;
  const auto inside =
      std::count_if(nees.begin(), nees.end(), [](double v) { return v <= kChi2_3_95; });
  return static_cast<double>(inside) / nees.size();
}

double NeesStats::mean() const {
  if (nees.empty()) return 0;
  return std::accumulate(nees.begin(), nees.end(), 0.0) / nees.size();
}

double NeesStats::rms_ratio() const {
  if (nees.empty()) return 0;
  const double e = std::accumulate(error_m2.begin(), error_m2.end(), 0.0);
  const double p = std::accumulate(predicted_m2.begin(), predicted_m2.end(), 0.0);
  return p > 0 ? std::sqrt(e / p) : 0;
}

LengthLine fit_length_line(const std::vector<double>& lengths_m, const std::vector<double>& dl_m) {
  LengthLine out;
  const size_t n = std::min(lengths_m.size(), dl_m.size());
  if (n == 0) return out;
  double sl = 0, sd = 0, sll = 0, sld = 0;
  for (size_t i = 0; i < n; ++i) {
    const double l = lengths_m[i], d = std::abs(dl_m[i]);
    sl += l, sd += d, sll += l * l, sld += l * d;
  }
  const double denom = n * sll - sl * sl;
  const double slope = denom > 0 ? (n * sld - sl * sd) / denom : 0.0;  // |Δl| per metre of L
  double a = 0;
  for (size_t i = 0; i < n; ++i) {
    a = std::max(a, std::abs(dl_m[i]) - std::max(slope, 0.0) * lengths_m[i]);
  }
  out.a_mm = a * 1e3;
  out.k = slope > 0 ? 1.0 / slope : std::numeric_limits<double>::infinity();
  return out;
}

namespace {

// The true reference point of the target in each frame, by frame index.
std::map<int64_t, Eigen::Vector3d> truth_points(const io::Sequence& seq) {
  std::map<int64_t, Eigen::Vector3d> out;
  for (const io::SequenceFrame& f : seq.frames) {
    if (!f.truth) continue;
    for (const io::ObjectTruth& o : f.truth->objects) {
      if (o.name == "target") out[f.index] = o.reference_point_in_ref_m;
    }
  }
  return out;
}

// Off by more than kSilentSigmas of its own Σ (or no usable Σ stated).
bool over_sigmas(const Eigen::Vector3d& e, const Eigen::Matrix3d& cov) {
  const std::optional<double> n = omni::nees(e, cov);
  return !n || *n > kSilentSigmas * kSilentSigmas;
}

}  // namespace

nlohmann::json score_sequence(const std::string& experiment, const io::Sequence& seq,
                              const std::vector<MeasuredRow>& rows, MethodScore* ms,
                              const Calibration* calibration) {
  const std::map<int64_t, Eigen::Vector3d> truth = truth_points(seq);
  struct Pt {
    Eigen::Vector3d measured, truth;
    std::string tag;
  };
  std::vector<std::optional<Pt>> pts;
  nlohmann::json nees = nlohmann::json::array();  // eᵀΣ⁻¹e of every point (the report's histogram)
  int silent = 0, failed = 0;
  for (const MeasuredRow& r : rows) {
    const auto t = truth.find(r.point.frame_id);
    if (!r.point.ok() || t == truth.end()) {
      pts.emplace_back();
      ++failed;
      continue;
    }
    pts.push_back(Pt{r.point.p_in_ref, t->second, r.tag});
    const Eigen::Vector3d e = r.point.p_in_ref - t->second;
    ms->nees.add(e, r.point.covariance_m2);
    if (calibration && omni::nees(e, r.point.covariance_m2)) {
      // p_C from p_R and the readings through the same model; the pose's own part does not
      // enter the calibration Jacobian.
      const TwoAxisModel& model = calibration->model;
      const double pan = r.point.pan_reading_rad, tilt = r.point.tilt_reading_rad;
      const Eigen::Vector3d p_in_cam =
          model.ref_from_cam_readings(pan, tilt).inverse() * r.point.p_in_ref;
      PointJacobians j;
      measured_point_jacobians(model, pan, tilt, Rigid3d::Identity(), p_in_cam, &j);
      ms->calibration_jacobians.push_back(j.calibration);
      ms->point_covariances.push_back(r.point.covariance_m2);
    }
    // NaN (left out of the histogram) where Σ_p is not positive definite.
    nees.push_back(omni::nees(e, r.point.covariance_m2).value_or(std::nan("")));
    for (int k = 0; k < 3; ++k) ms->xyz.add(e[k]);
    const bool sig = over_sigmas(e, r.point.covariance_m2), mm = !(e.norm() <= kSilentErrorM);
    ms->over_5_sigma += sig ? 1 : 0;
    ms->over_1_mm += mm ? 1 : 0;
    silent += sig || mm ? 1 : 0;
  }
  nlohmann::json distances = nlohmann::json::array();
  auto add_distance = [&](const Pt& a, const Pt& b) {
    const double d_true = (b.truth - a.truth).norm();
    const double d_meas = (b.measured - a.measured).norm();
    ms->distance.add(d_meas - d_true);
    ms->lengths_m.push_back(d_true);
    ms->dl_m.push_back(d_meas - d_true);
    if (std::abs(d_meas - d_true) > kSilentErrorM) {
      ++silent;
      ++ms->over_1_mm;
    }
    distances.push_back({{"true_mm", d_true * 1e3},
                         {"measured_mm", d_meas * 1e3},
                         {"error_mm", (d_meas - d_true) * 1e3}});
  };
  if (experiment == "T2") {
    // Distances from the first rail position (the seed's Table 2).
    if (!pts.empty() && pts.front()) {
      for (size_t k = 1; k < pts.size(); ++k) {
        if (pts[k]) add_distance(*pts.front(), *pts[k]);
      }
    }
  } else if (experiment == "R29") {
    for (size_t k = 0; k + 1 < pts.size(); ++k) {
      if (pts[k] && pts[k + 1]) add_distance(*pts[k], *pts[k + 1]);
    }
  } else if (experiment == "V7") {
    // Frames come in pairs: "... end1" then "... end2" of the same length.
    std::map<std::string, const Pt*> first_end;
    for (const auto& p : pts) {
      if (!p) continue;
      const std::string stem = p->tag.substr(0, p->tag.rfind(" end"));
      if (p->tag.size() >= 4 && p->tag.compare(p->tag.size() - 4, 4, "end1") == 0) {
        first_end[stem] = &*p;
      } else if (first_end.count(stem)) {
        add_distance(*first_end[stem], *p);
      }
    }
  }
  ms->silent_failures += silent;
  ms->failed_frames += failed;
  return {{"failed_frames", failed},
          {"silent_failures", silent},
          {"distances", distances},
          {"nees", nees}};
}

namespace {

// Σ_{i≠j} tr(M_i S M_j S) over the points of m (those with a calibration Jacobian), or NaN.
double shared_cross_terms(const MethodScore& m, const Calibration::Covariance& s) {
  using Square = Eigen::Matrix<double, Calibration::kNumParameters, Calibration::kNumParameters>;
  const size_t n = m.calibration_jacobians.size();
  if (n != m.point_covariances.size()) return std::nan("");
  // Σ_{i≠j} tr(M_i S M_j S) = tr((T S)²) − Σ_i tr((M_i S)²), T = Σ_i M_i.
  Square t = Square::Zero();
  double diagonal = 0;
  for (size_t i = 0; i < n; ++i) {
    const auto& j = m.calibration_jacobians[i];
    const Square mi = j.transpose() * m.point_covariances[i].inverse() * j;
    const Square mis = mi * s;
    diagonal += (mis * mis).trace();
    t += mi;
  }
  const Square ts = t * s;
  return (ts * ts).trace() - diagonal;
}

// The NEES mean's standard deviation over n points whose shared errors add `cross`.
double shared_spread(size_t n, double cross) {
  if (n == 0) return std::nan("");
  const double nd = static_cast<double>(n);
  return std::sqrt(std::max(0.0, 6.0 * nd + 2.0 * cross)) / nd;
}

}  // namespace

double nees_mean_sigma_shared(const std::vector<MethodScore>& groups,
                              const std::vector<const Calibration::Covariance*>& s) {
  if (groups.size() != s.size()) return std::nan("");
  size_t n = 0;
  double cross = 0;
  for (size_t g = 0; g < groups.size(); ++g) {
    n += groups[g].calibration_jacobians.size();
    cross += shared_cross_terms(groups[g], *s[g]);
  }
  return shared_spread(n, cross);
}

double nees_mean_sigma_shared(const MethodScore& m, const Calibration::Covariance& s) {
  return shared_spread(m.calibration_jacobians.size(), shared_cross_terms(m, s));
}

int calibrations_needed(int c, const std::vector<double>& sigma, double target, int cap) {
  double worst = 0;
  for (double s : sigma) {
    if (!std::isfinite(s)) return c;
    worst = std::max(worst, s);
  }
  if (worst <= target || c >= cap) return c;
  const double needed = std::ceil(c * (worst / target) * (worst / target) - 1e-9);
  return std::min(cap, std::max(c + 1, static_cast<int>(std::min(needed, 1e6))));
}

void append_score(const MethodScore& from, MethodScore* to) {
  auto add = [](const std::vector<double>& a, std::vector<double>* b) {
    b->insert(b->end(), a.begin(), a.end());
  };
  add(from.distance.errors_m, &to->distance.errors_m);
  add(from.xyz.errors_m, &to->xyz.errors_m);
  add(from.nees.nees, &to->nees.nees);
  add(from.nees.predicted_m2, &to->nees.predicted_m2);
  add(from.nees.error_m2, &to->nees.error_m2);
  add(from.lengths_m, &to->lengths_m);
  add(from.dl_m, &to->dl_m);
  to->silent_failures += from.silent_failures;
  to->over_5_sigma += from.over_5_sigma;
  to->over_1_mm += from.over_1_mm;
  to->failed_frames += from.failed_frames;
  to->calibration_jacobians.insert(to->calibration_jacobians.end(),
                                   from.calibration_jacobians.begin(),
                                   from.calibration_jacobians.end());
  to->point_covariances.insert(to->point_covariances.end(), from.point_covariances.begin(),
                               from.point_covariances.end());
}

namespace {

// The arrays of a MethodScore by their JSON names.
template <class Score, class F>
void for_each_array(Score& m, F f) {
  f("distance_errors_m", m.distance.errors_m);
  f("xyz_errors_m", m.xyz.errors_m);
  f("nees", m.nees.nees);
  f("predicted_m2", m.nees.predicted_m2);
  f("error_m2", m.nees.error_m2);
  f("lengths_m", m.lengths_m);
  f("dl_m", m.dl_m);
}

template <class Score, class F>
void for_each_count(Score& m, F f) {
  f("silent_failures", m.silent_failures);
  f("over_5_sigma", m.over_5_sigma);
  f("over_1_mm", m.over_1_mm);
  f("failed_frames", m.failed_frames);
}

}  // namespace

nlohmann::json score_to_json(const MethodScore& m) {
  nlohmann::json j = nlohmann::json::object();
  for_each_array(m, [&](const char* name, const std::vector<double>& v) {
    nlohmann::json a = nlohmann::json::array();
    for (double x : v) a.push_back(std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr));
    j[name] = a;
  });
  for_each_count(m, [&](const char* name, int n) { j[name] = n; });
  return j;
}

MethodScore score_from_json(const nlohmann::json& j, const std::string& file,
                            const std::string& field) {
  MethodScore m;
  if (!j.is_object()) throw FormatError(file, field, "expected an object");
  for_each_array(m, [&](const char* name, std::vector<double>& v) {
    const std::string where = field + "." + name;
    if (!j.contains(name) || !j[name].is_array())
      throw FormatError(file, where, "expected an array");
    for (size_t i = 0; i < j[name].size(); ++i) {
      const nlohmann::json& x = j[name][i];
      if (!x.is_number() && !x.is_null()) {
        throw FormatError(file, where + "[" + std::to_string(i) + "]", "expected a number");
      }
      v.push_back(x.is_null() ? std::nan("") : x.get<double>());
    }
  });
  for_each_count(m, [&](const char* name, int& n) {
    if (!j.contains(name) || !j[name].is_number_integer()) {
      throw FormatError(file, field + "." + name, "expected an integer");
    }
    n = j[name].get<int>();
  });
  return m;
}

nlohmann::json method_json(const MethodScore& m, bool with_uncertainty, bool v7) {
  nlohmann::json j = {{"mean_abs_err_mm", m.distance.mean_abs_mm()},
                      {"max_abs_err_mm", m.distance.max_abs_mm()},
                      {"rms_err_mm", m.distance.rms_mm()},
                      {"points", m.distance.size()},
                      {"xyz_rms_err_mm", m.xyz.rms_mm()},
                      {"xyz_max_abs_err_mm", m.xyz.max_abs_mm()},
                      {"silent_failures", m.silent_failures},
                      {"over_5_sigma", m.over_5_sigma},
                      {"over_1_mm", m.over_1_mm},
                      {"failed_frames", m.failed_frames}};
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
    j["K"] = std::isfinite(line.k) ? nlohmann::json(line.k) : nlohmann::json(nullptr);
  }
  return j;
}

}  // namespace omni::study
