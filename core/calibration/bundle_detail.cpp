#include "core/calibration/bundle_detail.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <sstream>

#include "core/common/error.hpp"
#include "core/geometry/axis_line_manifold.hpp"

namespace omni::detail {

ModelBlocks::ModelBlocks(const TwoAxisModel& m) {
  pack_axis_line(m.axis1, axis1);
  pack_axis_line(m.axis2, axis2);
  const EncoderLinear e1 = EncoderLinear::from_model(m.encoder1);
  const EncoderLinear e2 = EncoderLinear::from_model(m.encoder2);
  scale1[0] = e1.p[0];
  scale2[0] = e2.p[0];
  for (int i = 0; i < 4; ++i) {
    harm1[i] = e1.p[1 + i];
    harm2[i] = e2.p[1 + i];
  }
}

TwoAxisModel ModelBlocks::model() const {
  TwoAxisModel m;
  m.axis1 = unpack_axis_line(axis1);
  m.axis2 = unpack_axis_line(axis2);
  EncoderLinear e1, e2;
  e1.p[0] = scale1[0];
  e2.p[0] = scale2[0];
  for (int i = 0; i < 4; ++i) {
    e1.p[1 + i] = harm1[i];
    e2.p[1 + i] = harm2[i];
  }
  m.encoder1 = e1.to_model();
  m.encoder2 = e2.to_model();
  return m;
}

void check_observable_ranges(const std::string& what, int views, double pan_range_rad,
                             double tilt_range_rad, const BundleOptions& options) {
  if (views < options.min_views) {
    std::ostringstream msg;
    msg << what << ": too few views (" << views << "; at least " << options.min_views
        << " are needed)";
    throw CalibrationError(msg.str());
  }
  const double lim = options.min_range_deg * M_PI / 180.0;
  const double ranges[2] = {pan_range_rad, tilt_range_rad};
  for (int k = 0; k < 2; ++k) {
    if (ranges[k] < lim) {
      std::ostringstream msg;
      msg << what << ": axis " << k + 1 << " (" << (k == 0 ? "pan" : "tilt") << ") turns only "
          << ranges[k] * 180.0 / M_PI << " deg over the data (at least " << options.min_range_deg
          << " deg are needed to observe it" << (ranges[k] == 0 ? "; one static pose" : "") << ")";
      throw CalibrationError(msg.str());
    }
  }
}

BundleProblem::BundleProblem(const TwoAxisModel& start)
    : problem([] {
        ceres::Problem::Options po;
        po.manifold_ownership = ceres::TAKE_OWNERSHIP;
        return po;
      }()),
      model(start) {}

void BundleProblem::add_model_blocks(const BundleOptions& options) {
  ModelBlocks* b = &model;
  std::array<bool, Calibration::kNumParameters>& est = estimated;
  est.fill(false);
  problem.AddParameterBlock(b->axis1, 6, new AxisLineManifold);
  problem.AddParameterBlock(b->axis2, 6, new AxisLineManifold);
  for (int i = 0; i < 8; ++i) est[i] = true;
  double* scales[2] = {b->scale1, b->scale2};
  double* harms[2] = {b->harm1, b->harm2};
  const double ranges[2] = {range.pan_span_rad(), range.tilt_span_rad()};
  for (int k = 0; k < 2; ++k) {
    problem.AddParameterBlock(scales[k], 1);
    problem.AddParameterBlock(harms[k], 4);
    if (options.estimate_scale) {
      est[8 + 5 * k] = true;
    } else {
      problem.SetParameterBlockConstant(scales[k]);
    }
    bool harmonics = false;
    switch (options.harmonics) {
      case BundleOptions::Harmonics::Estimate:
        harmonics = true;
        break;
      case BundleOptions::Harmonics::Fixed:
        harmonics = false;
        break;
      case BundleOptions::Harmonics::Auto:
        harmonics = ranges[k] >= options.harmonics_min_range_deg * M_PI / 180.0;
        break;
    }
    if (harmonics) {
      for (int i = 0; i < 4; ++i) est[9 + 5 * k + i] = true;
    } else {
      problem.SetParameterBlockConstant(harms[k]);
    }
  }
}

Weighting* BundleProblem::add_weighting(const std::string& name, double sigma0_px) {
  weightings.emplace_back();
  initial_sigma_px.push_back(sigma0_px);
  set_names.push_back(name);
  return &weightings.back();
}

PointSet* BundleProblem::add_set(const PinholeKud& cam, std::vector<Eigen::Vector3d> points,
                                 std::vector<Eigen::Vector2d> pixels, const Weighting* weighting,
                                 int camera) {
  PointSet s;
  s.k = cam.parameters();
  s.points = std::move(points);
  s.pixels = std::move(pixels);
  s.weights.assign(s.points.size(), 1.0);
  s.weighting = weighting;
  s.camera = camera;
  sets.push_back(std::move(s));
  return &sets.back();
}

void BundleProblem::add_corrections(std::vector<std::array<double, 2>>* corr,
                                    const BundleOptions& options) {
  const bool use_corr = options.pan_repeatability_rad > 0 && options.tilt_repeatability_rad > 0;
  for (auto& c : *corr) {
    problem.AddParameterBlock(c.data(), 2);
    if (use_corr) {
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<CorrectionPrior, 2, 2>(new CorrectionPrior{
              1.0 / options.pan_repeatability_rad, 1.0 / options.tilt_repeatability_rad}),
          nullptr, c.data());
      eliminate.push_back(c.data());
    } else {
      problem.SetParameterBlockConstant(c.data());
    }
  }
}

namespace {

// Raw pixel errors |π − u| of every point of every block at the current parameters.
void pixel_errors(const std::vector<PixelBlock>& blocks, std::vector<std::vector<double>>* err) {
  err->resize(blocks.size());
  std::vector<double> r;
  for (size_t b = 0; b < blocks.size(); ++b) {
    const PointSet& s = *blocks[b].set;
    r.resize(2 * s.points.size());
    blocks[b].cost->Evaluate(blocks[b].params.data(), r.data(), nullptr);
    auto& e = (*err)[b];
    e.resize(s.points.size());
    for (size_t i = 0; i < s.points.size(); ++i) {
      const double w = s.weights[i] * s.weighting->inv_sigma;
      e[i] = std::hypot(r[2 * i], r[2 * i + 1]) / w;
    }
  }
}

}  // namespace

void solve_robust(BundleProblem* bp, const BundleOptions& options, ResidualStats* stats,
                  BundleReport* report) {
  ceres::Problem* problem = &bp->problem;
  std::vector<PixelBlock>& blocks = bp->blocks;
  const int num_cameras = bp->num_cameras;
  ceres::Solver::Options so;
  so.num_threads = std::max(1, options.num_threads);
  so.max_num_iterations = options.max_iterations;
  so.function_tolerance = 1e-10;
  so.parameter_tolerance = 1e-12;
  so.gradient_tolerance = 1e-12;
  so.logging_type = ceres::SILENT;
  if (!bp->eliminate.empty()) {
    so.linear_solver_type = ceres::DENSE_SCHUR;
    auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
    std::vector<double*> all;
    problem->GetParameterBlocks(&all);
    for (double* p : all) ordering->AddElementToGroup(p, 1);
    for (double* p : bp->eliminate) ordering->AddElementToGroup(p, 0);
    so.linear_solver_ordering = ordering;
  } else {
    so.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  }
  // One pixel σ per data set (checkerboard corners and dot centres differ several-fold).
  const size_t num_groups = bp->weightings.size();
  std::map<const Weighting*, size_t> group_of;
  for (size_t g = 0; g < num_groups; ++g) group_of[&bp->weightings[g]] = g;
  std::vector<size_t> block_group(blocks.size());
  for (size_t b = 0; b < blocks.size(); ++b) block_group[b] = group_of.at(blocks[b].set->weighting);
  const bool estimate_sigma = !(options.pixel_sigma_px > 0);
  for (size_t g = 0; g < num_groups; ++g) {
    bp->weightings[g].inv_sigma =
        1.0 / (estimate_sigma ? std::max(1e-4, bp->initial_sigma_px[g]) : options.pixel_sigma_px);
  }
  int total_points = 0;
  std::vector<int> group_points(num_groups, 0);
  for (size_t b = 0; b < blocks.size(); ++b) {
    const int n = static_cast<int>(blocks[b].set->points.size());
    total_points += n;
    group_points[block_group[b]] += n;
  }

  const auto t0 = std::chrono::steady_clock::now();
  int iterations = 0;
  double final_cost = 0;
  std::vector<std::vector<double>> err;
  const int rounds = 1 + std::max(0, options.robust_rounds) + (estimate_sigma ? 1 : 0);
  for (int round = 0; round < rounds; ++round) {
    ceres::Solver::Summary summary;
    ceres::Solve(so, problem, &summary);
    iterations += static_cast<int>(summary.iterations.size());
    final_cost = summary.final_cost;
    if (summary.termination_type == ceres::FAILURE || !std::isfinite(summary.final_cost)) {
      throw CalibrationError("bundle calibration: the solver failed: " + summary.message);
    }
    if (round + 1 == rounds) break;
    // Warm restarts: the solution moves little, start with a wide trust region.
    so.initial_trust_region_radius = 1e12;
    pixel_errors(blocks, &err);
    // σ per data set from its inliers' errors (2 coordinates per point, the parameter count is
    // negligible).
    bool changed = false;
    if (estimate_sigma) {
      std::vector<double> sq(num_groups, 0.0);
      std::vector<int> n(num_groups, 0);
      for (size_t b = 0; b < blocks.size(); ++b) {
        const size_t g = block_group[b];
        const double cut = options.huber_threshold / bp->weightings[g].inv_sigma;
        for (double v : err[b])
          if (v <= 2 * cut) {
            sq[g] += v * v;
            ++n[g];
          }
      }
      for (size_t g = 0; g < num_groups; ++g) {
        if (n[g] == 0) continue;
        const double sigma = std::max(1e-4, std::sqrt(sq[g] / (2.0 * n[g])));
        if (std::abs(sigma * bp->weightings[g].inv_sigma - 1.0) > 0.1) changed = true;
        bp->weightings[g].inv_sigma = 1.0 / sigma;
      }
    }
    for (size_t b = 0; b < blocks.size(); ++b) {
      PointSet& s = *blocks[b].set;
      const double inv_sigma = s.weighting->inv_sigma;
      for (size_t i = 0; i < s.points.size(); ++i) {
        const double z = err[b][i] * inv_sigma;
        const double w =
            z <= options.huber_threshold ? 1.0 : std::sqrt(options.huber_threshold / z);
        if (std::abs(w - s.weights[i]) > 1e-3) changed = true;
        s.weights[i] = w;
      }
    }
    if (!changed) break;
  }
  const auto t1 = std::chrono::steady_clock::now();

  pixel_errors(blocks, &err);
  double sq = 0, mx = 0;
  int outliers = 0;
  std::vector<double> cam_sq(num_cameras, 0.0);
  std::vector<int> cam_n(num_cameras, 0);
  for (size_t b = 0; b < blocks.size(); ++b) {
    const PointSet& s = *blocks[b].set;
    for (size_t i = 0; i < s.points.size(); ++i) {
      sq += err[b][i] * err[b][i];
      mx = std::max(mx, err[b][i]);
      if (s.weights[i] < 1.0) ++outliers;
      if (s.camera >= 0 && s.camera < num_cameras) {
        cam_sq[s.camera] += err[b][i] * err[b][i];
        cam_n[s.camera]++;
      }
    }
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
  if (report) {
    report->iterations = iterations;
    report->final_cost = final_cost;
    report->solve_seconds = std::chrono::duration<double>(t1 - t0).count();
    report->pixel_sigma_px.clear();
    for (const Weighting& w : bp->weightings) report->pixel_sigma_px.push_back(1.0 / w.inv_sigma);
  }
}

Calibration::Covariance model_covariance(ceres::Problem* problem, const ModelBlocks& b,
                                         const BundleOptions& options, BundleReport* report) {
  const auto t0 = std::chrono::steady_clock::now();
  ceres::Covariance::Options co;
  co.algorithm_type = ceres::SPARSE_QR;
  co.num_threads = std::max(1, options.num_threads);
  co.apply_loss_function = false;
  ceres::Covariance cov(co);
  const std::vector<const double*> blocks = b.ordered();
  std::vector<std::pair<const double*, const double*>> pairs;
  for (size_t i = 0; i < blocks.size(); ++i)
    for (size_t j = i; j < blocks.size(); ++j) pairs.emplace_back(blocks[i], blocks[j]);
  if (!cov.Compute(pairs, problem)) {
    throw CalibrationError(
        "bundle calibration: the Jacobian is rank deficient, some parameter is not observable "
        "from these data (too small an angle range, too few views, collinear views or a single "
        "static pose); ceres::Covariance could not invert it");
  }
  Eigen::Matrix<double, 18, 18, Eigen::RowMajor> out;
  if (!cov.GetCovarianceMatrixInTangentSpace(blocks, out.data())) {
    throw CalibrationError("bundle calibration: covariance extraction failed");
  }
  Calibration::Covariance c = out;
  if (!c.allFinite()) {
    throw CalibrationError("bundle calibration: the covariance is not finite (unobservable data)");
  }
  const double dir_lim = options.max_direction_sigma_deg * M_PI / 180.0;
  for (int k = 0; k < 2; ++k) {
    const double sd = std::sqrt(std::max(c(4 * k, 4 * k), c(4 * k + 1, 4 * k + 1)));
    const double sp = std::sqrt(std::max(c(4 * k + 2, 4 * k + 2), c(4 * k + 3, 4 * k + 3)));
    if (sd > dir_lim || sp > options.max_point_sigma_m) {
      std::ostringstream msg;
      msg << "bundle calibration: axis " << k + 1 << " is too weakly observed by these data (σ "
          << sd * 180.0 / M_PI << " deg in direction, " << sp * 1e3 << " mm in position; limits "
          << options.max_direction_sigma_deg << " deg, " << options.max_point_sigma_m * 1e3
          << " mm): widen the angle range or add views";
      throw CalibrationError(msg.str());
    }
  }
  if (report) {
    report->covariance_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  return c;
}

void finish_calibration(BundleProblem* bp, const std::vector<std::array<double, 2>>& corrections,
                        const BundleOptions& options, const char* method, Calibration* out,
                        BundleReport* report) {
  if (options.compute_covariance) {
    out->covariance = model_covariance(&bp->problem, bp->model, options, report);
  }
  out->model = bp->model.model();
  out->estimated = bp->estimated;
  out->pan_repeatability_rad = options.pan_repeatability_rad;
  out->tilt_repeatability_rad = options.tilt_repeatability_rad;
  out->valid_range = bp->range;
  out->provenance.method = method;
  out->provenance.date_utc = utc_now_iso8601();
  out->provenance.software_version = software_version();
  if (bp->weightings.size() > 1) {
    std::ostringstream notes;
    notes << "pixel sigma per data set:";
    for (size_t g = 0; g < bp->weightings.size(); ++g) {
      notes << (g ? ", " : " ") << bp->set_names[g] << " " << 1.0 / bp->weightings[g].inv_sigma
            << " px";
    }
    out->provenance.notes = notes.str();
  }
  if (report) {
    report->view_corrections_rad.clear();
    for (const auto& c : corrections) report->view_corrections_rad.emplace_back(c[0], c[1]);
  }
}

}  // namespace omni::detail
