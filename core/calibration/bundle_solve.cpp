// Solving the bundle's problem (bundle_problem.cpp assembles it): the solver's options and Schur
// ordering, and the robust solve with variance components (docs/calibration.md "Bundle").
// bundle_finish.cpp makes the solution a Calibration.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <set>

#include "core/calibration/bundle_detail.hpp"
#include "core/calibration/normal_equations.hpp"
#include "core/common/error.hpp"

namespace omni::detail {

namespace {

// Raw pixel errors |π − u| of every point of every block at the current parameters (evaluated
// with unit weights, restored afterwards).
void pixel_errors(const std::vector<PixelBlock>& blocks, std::vector<std::vector<double>>* err) {
  err->resize(blocks.size());
  std::vector<double> r, kept;
  for (size_t b = 0; b < blocks.size(); ++b) {
    PointSet& s = *blocks[b].set;
    kept = s.weights;
    std::fill(s.weights.begin(), s.weights.end(), 1.0);
    r.resize(2 * s.points.size());
    blocks[b].cost->Evaluate(blocks[b].params.data(), r.data(), nullptr);
    s.weights = kept;
    auto& e = (*err)[b];
    e.resize(s.points.size());
    for (size_t i = 0; i < s.points.size(); ++i) {
      e[i] = std::hypot(r[2 * i], r[2 * i + 1]) / s.weighting->inv_sigma;
    }
  }
}

}  // namespace

ceres::Solver::Options solver_options(BundleProblem* bp, const BundleOptions& options) {
  ceres::Solver::Options so;
  // One thread: Ceres's multi-threaded evaluation and Schur elimination add their partial sums
  // in the order the threads finish, so the result would depend on the schedule.
  so.num_threads = 1;
  so.max_num_iterations = options.max_iterations;
  so.function_tolerance = 1e-10;
  so.parameter_tolerance = 1e-12;
  so.gradient_tolerance = 1e-12;
  so.logging_type = ceres::SILENT;
  if (!bp->eliminate.empty()) {
    so.linear_solver_type = ceres::DENSE_SCHUR;
    // Ceres keeps the blocks of one group in address order, and the elimination sums in the
    // order of its blocks. The corrections (group 0, eliminated) are one array, so their
    // addresses are the order they were added in; every other block is a group of its own,
    // numbered in the order the residuals first use it. The sums then follow the data, not the
    // heap's layout, so a calibration is the same bit for bit whatever the process ran before.
    auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
    std::set<const double*> seen;
    for (double* p : bp->eliminate) {
      ordering->AddElementToGroup(p, 0);
      seen.insert(p);
    }
    int group = 1;
    std::vector<ceres::ResidualBlockId> residuals;
    bp->problem.GetResidualBlocks(&residuals);  // in the order they were added
    std::vector<double*> params;
    for (const ceres::ResidualBlockId r : residuals) {
      bp->problem.GetParameterBlocksForResidualBlock(r, &params);
      for (double* p : params) {
        if (seen.insert(p).second) ordering->AddElementToGroup(p, group++);
      }
    }
    std::vector<double*> all;  // blocks in no residual, if any (address order: no sums)
    bp->problem.GetParameterBlocks(&all);
    for (double* p : all) {
      if (seen.insert(p).second) ordering->AddElementToGroup(p, group++);
    }
    so.linear_solver_ordering = ordering;
  } else {
    so.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  }
  return so;
}

ceres::Solver::Summary solve_once(BundleProblem* bp, const ceres::Solver::Options& so) {
  ceres::Solver::Summary summary;
  ceres::Solve(so, &bp->problem, &summary);
  if (summary.termination_type == ceres::FAILURE || !std::isfinite(summary.final_cost)) {
    throw CalibrationError("bundle calibration: the solver failed: " + summary.message);
  }
  return summary;
}

namespace {

// The trimmed estimator's consistency factors: E[z² | z inside c] / E[z²] for a Gaussian error
// of unit σ per coordinate, c the Huber threshold: 2-D (a point's error norm, Rayleigh):
// (1 − (c²/2 + 1)e^(−c²/2)) / (1 − e^(−c²/2)), 0.9494 at c = 3; 1-D (a correction's prior):
// (1 − 2cφ(c) − 2Q(c)) / (1 − 2Q(c)), 0.9733 at c = 3.
double trimmed_consistency_2d(double c) {
  const double e = std::exp(-0.5 * c * c);
  return (1.0 - (0.5 * c * c + 1.0) * e) / (1.0 - e);
}
double trimmed_consistency_1d(double c) {
  const double two_q = std::erfc(c / std::sqrt(2.0));
  const double phi = std::exp(-0.5 * c * c) / std::sqrt(2.0 * M_PI);
  return (1.0 - 2.0 * c * phi - two_q) / (1.0 - two_q);
}

// Förstner's update of one variance component, trimmed: σ² ← σ² · Σ_in r² / (κ · r_in), the sum
// over the group's inliers (Huber weight 1), r_in = (n − tr(N⁻¹N_g))·n_in/n their share of the
// group's redundancy (leverage spread evenly), κ the trimmed consistency factor. A gross outlier
// (another target, a stage that had not settled) then cannot inflate the σ it is judged by.
// Returns the relative change of σ (0 when not estimable).
double update_component(double sq_in, double rows_in, double rows, double trace, double kappa,
                        double* inv_sigma, VarianceEstimate* est) {
  const double sigma = 1.0 / *inv_sigma;
  const double r = rows - trace;
  const double r_in = rows > 0 ? r * rows_in / rows : 0.0;
  est->observations = static_cast<int>(rows);
  est->redundancy = r;
  if (!(r_in >= 5.0) || !(sq_in > 0)) {
    est->estimated = false;
    est->sigma = sigma;
    est->sigma_of_sigma = 0;
    char note[160];
    std::snprintf(note, sizeof note,
                  "not estimable from these data (redundancy %.1f of %.0f): the start value is "
                  "used",
                  r, rows);
    est->note = note;
    return 0.0;
  }
  const double sigma_new = sigma * std::sqrt(sq_in / (kappa * r_in));
  est->estimated = true;
  est->sigma = sigma_new;
  est->sigma_of_sigma = sigma_new / std::sqrt(2.0 * r_in);
  est->note.clear();
  *inv_sigma = 1.0 / sigma_new;
  return std::abs(sigma_new / sigma - 1.0);
}

}  // namespace

void solve_robust(BundleProblem* bp, const BundleOptions& options, Calibration* out,
                  BundleReport* report) {
  std::vector<PixelBlock>& blocks = bp->blocks;
  const int num_cameras = bp->num_cameras;
  ceres::Solver::Options so = solver_options(bp, options);
  const size_t num_groups = bp->weightings.size();
  const bool estimate_sigma = !(options.pixel_sigma_px > 0);
  const bool estimate_rep = options.estimate_repeatability && !bp->priors.empty();
  for (size_t g = 0; g < num_groups; ++g) {
    bp->weightings[g].inv_sigma =
        1.0 / (estimate_sigma ? std::max(1e-4, bp->initial_sigma_px[g]) : options.pixel_sigma_px);
  }
  NoiseEstimates& noise = out->noise;
  noise = NoiseEstimates{};
  noise.pixel.resize(num_groups);
  for (size_t g = 0; g < num_groups; ++g) {
    noise.pixel[g].name = bp->set_names[g];
    noise.pixel[g].sigma = 1.0 / bp->weightings[g].inv_sigma;
    if (!estimate_sigma) noise.pixel[g].note = "given";
  }
  noise.pan.name = "pan";
  noise.tilt.name = "tilt";
  noise.pan.sigma = options.pan_repeatability_rad;
  noise.tilt.sigma = options.tilt_repeatability_rad;
  if (!estimate_rep) {
    const char* why = bp->priors.empty() ? "readings taken as exact (no corrections)" : "given";
    noise.pan.note = noise.tilt.note = why;
  }
  const double kappa = trimmed_consistency_2d(options.huber_threshold);
  const double kappa1 = trimmed_consistency_1d(options.huber_threshold);

  const auto t0 = std::chrono::steady_clock::now();
  int iterations = 0;
  double final_cost = 0;
  std::vector<std::vector<double>> err;
  // Start weights with bounded influence (Cauchy at 3× the robust scale of the start's errors,
  // per noise group): a plain least-squares first solve would let a few gross outliers (views
  // of another target) pull the whole solution off, after which Huber weights cannot recover
  // it. From the second round on the weights are Huber's at 3σ.
  pixel_errors(blocks, &err);
  {
    std::map<const Weighting*, std::vector<double>> by_group;
    for (size_t b = 0; b < blocks.size(); ++b) {
      auto& v = by_group[blocks[b].set->weighting];
      v.insert(v.end(), err[b].begin(), err[b].end());
    }
    std::map<const Weighting*, double> scale;
    for (auto& [w, v] : by_group) {
      std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
      scale[w] = std::max(v[v.size() / 2] / 1.1774, 1.0 / w->inv_sigma);
    }
    for (size_t b = 0; b < blocks.size(); ++b) {
      PointSet& s = *blocks[b].set;
      const double k = options.huber_threshold * scale.at(s.weighting);
      for (size_t i = 0; i < s.points.size(); ++i) {
        const double u = err[b][i] / k;
        s.weights[i] = 1.0 / std::sqrt(1.0 + u * u);
      }
    }
  }
  bool converged = false;
  double last_change = 0;
  std::string last_changing;
  bool weights_changed = false;
  for (int round = 0; round < options.max_rounds; ++round) {
    const ceres::Solver::Summary summary = solve_once(bp, so);
    iterations += static_cast<int>(summary.iterations.size());
    final_cost = summary.final_cost;
    noise.rounds = round + 1;
    if (summary.termination_type == ceres::NO_CONVERGENCE) {
      // A healthy bundle converges in tens of iterations; one that does not will not be
      // rescued by more rounds.
      char note[200];
      std::snprintf(note, sizeof note,
                    "the solver did not converge in %d iterations (round %d): the start or the "
                    "data are too far from what the two-axis model can fit",
                    options.max_iterations, round + 1);
      bp->unsettled = note;
      break;
    }
    // Warm restarts: the solution moves little, start with a wide trust region.
    so.initial_trust_region_radius = 1e12;
    pixel_errors(blocks, &err);
    bool changed = false;
    // Huber's weights at c = 3σ, redescending beyond g (the inconsistent-view threshold, 8σ):
    // w² z² grows as c·z up to g, then falls as c·g²/z, so a gross outlier (a view of another
    // target) loses its pull instead of keeping a constant one. Gaussian errors never reach g.
    const double c = options.huber_threshold;
    const double g = std::max(c, options.quality.inconsistent_view_sigmas);
    auto huber = [c, g, &changed](double z, double* w) {
      const double nw = z <= c ? 1.0 : z <= g ? std::sqrt(c / z) : std::sqrt(c / z) * g / z;
      if (std::abs(nw - *w) > 1e-3) changed = true;
      *w = nw;
    };
    for (size_t b = 0; b < blocks.size(); ++b) {
      PointSet& s = *blocks[b].set;
      for (size_t i = 0; i < s.points.size(); ++i) {
        huber(err[b][i] * s.weighting->inv_sigma, &s.weights[i]);
      }
    }
    for (PriorBlock& pb : bp->priors) {
      pb.inlier[0] = std::abs(pb.correction[0]) * bp->prior.inv_sigma_pan <= c;
      pb.inlier[1] = std::abs(pb.correction[1]) * bp->prior.inv_sigma_tilt <= c;
    }
    if (!estimate_sigma && !estimate_rep) {
      if (!changed) {
        converged = true;
        break;
      }
      continue;
    }
    // Variance components at this solution with these weights (Förstner).
    const NormalSummary ns = summarise_normal_equations(*bp, options.num_threads);
    if (!ns.positive_definite) break;  // the gates name the weak direction
    double change = 0;
    std::string changing;  // the component that changed most, for the note if it never settles
    const auto track = [&](double c, const std::string& name) {
      if (c > change) {
        change = c;
        changing = name;
      }
    };
    if (estimate_sigma) {
      for (size_t g = 0; g < num_groups; ++g) {
        track(update_component(ns.pixel_sq_in[g], ns.pixel_rows_in[g], ns.pixel_rows[g],
                               ns.pixel_trace[g], kappa, &bp->weightings[g].inv_sigma,
                               &noise.pixel[g]),
              "pixel sigma of " + noise.pixel[g].name);
      }
    }
    if (estimate_rep) {
      for (int a = 0; a < 2; ++a) {
        track(update_component(ns.prior_sq_in[a], ns.prior_rows_in[a], ns.prior_rows[a],
                               ns.prior_trace[a], kappa1,
                               a == 0 ? &bp->prior.inv_sigma_pan : &bp->prior.inv_sigma_tilt,
                               a == 0 ? &noise.pan : &noise.tilt),
              a == 0 ? "pan repeatability" : "tilt repeatability");
      }
    }
    last_changing = changing;
    last_change = change;
    weights_changed = changed;
    if (!changed && change < options.noise_tolerance) {
      converged = true;
      break;
    }
  }
  if (!converged && bp->unsettled.empty()) {
    // Say what kept moving and what the user can do about it. The weights follow the σ they are
    // judged by, so a σ still moving explains moving weights; weights alone are outliers.
    char note[400];
    if (last_change < options.noise_tolerance && weights_changed) {
      std::snprintf(note, sizeof note,
                    "the robust weights did not settle in %d rounds (points kept moving across the "
                    "outlier threshold; last noise change %.2g): look for views of another target "
                    "or a stage that had not settled",
                    options.max_rounds, last_change);
    } else {
      std::snprintf(note, sizeof note,
                    "the noise estimates did not settle in %d rounds (the %s still changed by "
                    "%.2g): these data barely tell it from the other noise components; give it "
                    "(--pixel-sigma or --repeatability-deg) or add views",
                    options.max_rounds, last_changing.c_str(), last_change);
    }
    bp->unsettled = note;
  }
  const auto t1 = std::chrono::steady_clock::now();

  // Statistics at the final solution.
  pixel_errors(blocks, &err);

  ResidualStats* stats = &out->residuals;
  double sq = 0, mx = 0;
  int outliers = 0, total_points = 0;
  std::vector<double> cam_sq(num_cameras, 0.0);
  std::vector<int> cam_n(num_cameras, 0);
  const size_t num_sets = bp->data_sets.size();
  std::vector<std::vector<double>> set_err(num_sets);
  std::vector<double> set_sq(num_sets, 0.0);
  std::vector<int> set_outliers(num_sets, 0);
  std::map<const Weighting*, size_t> group_of;
  for (size_t g = 0; g < num_groups; ++g) group_of[&bp->weightings[g]] = g;
  std::vector<int> group_points(num_groups, 0);
  // Views whose points are far beyond the pixel noise.
  std::vector<double> view_z2(bp->priors.size(), 0.0), view_n(bp->priors.size(), 0.0);
  for (size_t b = 0; b < blocks.size(); ++b) {
    const PointSet& s = *blocks[b].set;
    const size_t g = group_of.at(s.weighting);
    const size_t d = static_cast<size_t>(bp->weighting_data_set[g]);
    group_points[g] += static_cast<int>(s.points.size());
    const double inv = s.weighting->inv_sigma;
    for (size_t i = 0; i < s.points.size(); ++i) {
      const double e = err[b][i];
      sq += e * e;
      mx = std::max(mx, e);
      ++total_points;
      set_err[d].push_back(e);
      set_sq[d] += e * e;
      if (e * inv > options.huber_threshold) {
        ++outliers;
        ++set_outliers[d];
      }
      if (s.camera >= 0 && s.camera < num_cameras) {
        cam_sq[s.camera] += e * e;
        cam_n[s.camera]++;
      }
      if (blocks[b].prior >= 0) {
        view_z2[blocks[b].prior] += 0.5 * e * e * inv * inv;
        view_n[blocks[b].prior] += 1;
      }
    }
  }
  for (size_t k = 0; k < bp->priors.size(); ++k) {
    bp->priors[k].inconsistent = view_n[k] > 0 && std::sqrt(view_z2[k] / view_n[k]) >
                                                      options.quality.inconsistent_view_sigmas;
  }
  stats->observations = total_points;
  stats->rms_px = total_points > 0 ? std::sqrt(sq / (2.0 * total_points)) : 0.0;
  stats->max_px = mx;
  stats->outliers = outliers;
  double pooled = 0;
  for (size_t g = 0; g < num_groups; ++g) {
    const double sigma = 1.0 / bp->weightings[g].inv_sigma;
    pooled += group_points[g] * sigma * sigma;
  }
  stats->pixel_sigma_px = total_points > 0 ? std::sqrt(pooled / total_points) : 0.0;
  stats->per_camera_rms_px.clear();
  for (int c = 0; c < num_cameras; ++c) {
    stats->per_camera_rms_px.push_back(cam_n[c] ? std::sqrt(cam_sq[c] / (2.0 * cam_n[c])) : 0.0);
  }
  out->quality.data_sets.clear();
  for (size_t d = 0; d < num_sets; ++d) {
    DataSetFit f;
    f.name = bp->data_sets[d].name;
    f.points = static_cast<int>(set_err[d].size());
    f.outliers = set_outliers[d];
    f.rms_px = f.points ? std::sqrt(set_sq[d] / (2.0 * f.points)) : 0.0;
    std::vector<double>& e = set_err[d];
    if (!e.empty()) {
      std::nth_element(e.begin(), e.begin() + e.size() / 2, e.end());
      f.robust_sigma_px = e[e.size() / 2] / 1.1774;  // Rayleigh median = σ·√(2 ln 2)
    }
    f.view_sigma_px = bp->data_sets[d].view_sigma_px;
    for (const PriorBlock& pb : bp->priors) {
      if (pb.data_set != static_cast<int>(d)) continue;
      ++f.views;
      const double z = std::max(std::abs(pb.correction[0]) * bp->prior.inv_sigma_pan,
                                std::abs(pb.correction[1]) * bp->prior.inv_sigma_tilt);
      if (pb.inconsistent) {
        ++f.inconsistent_views;
        if (f.inconsistent_view_names.size() < 8) f.inconsistent_view_names.push_back(pb.name);
      }
      if (z > options.huber_threshold) ++f.outlier_views;
    }
    out->quality.data_sets.push_back(f);
  }
  if (report) {
    report->iterations = iterations;
    report->final_cost = final_cost;
    report->solve_seconds = std::chrono::duration<double>(t1 - t0).count();
    report->pixel_sigma_px.clear();
    for (const Weighting& w : bp->weightings) report->pixel_sigma_px.push_back(1.0 / w.inv_sigma);
  }
}

Calibration solve_bundle(BundleProblem* bp, const BundleOptions& options, const char* method,
                         BundleReport* report) {
  Calibration out;
  solve_robust(bp, options, &out, report);
  finish_calibration(bp, options, method, &out, report);
  return out;
}

}  // namespace omni::detail
