// The bundle's problem assembly: the model's parameter blocks, the data sets, their weightings
// and point sets, the angle corrections with their priors (docs/calibration.md "Bundle").
// Solving it is bundle_solve.cpp.
#include <cmath>
#include <sstream>

#include "core/calibration/bundle_detail.hpp"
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

BundleProblem::BundleProblem(const TwoAxisModel& start, const ReadingRange& readings,
                             const BundleOptions& options)
    : BundleProblem(start) {
  range = readings;
  add_model_blocks(options);
}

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
    // Auto and not seen by the data: estimated under the prior of the stage's bound.
    const bool with_prior = !harmonics && options.harmonics == BundleOptions::Harmonics::Auto &&
                            options.harmonic_bound_rad > 0;
    if (harmonics || with_prior) {
      for (int i = 0; i < 4; ++i) est[9 + 5 * k + i] = true;
    } else {
      problem.SetParameterBlockConstant(harms[k]);
    }
    if (with_prior) {
      const double inv_sigma = std::sqrt(6.0) / options.harmonic_bound_rad;
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<HarmonicPrior, 4, 4>(new HarmonicPrior{inv_sigma}),
          nullptr, harms[k]);
      harmonic_priors.emplace_back(harms[k], inv_sigma);
    }
  }
}

int BundleProblem::add_data_set(const std::string& name, double view_sigma_px) {
  data_sets.push_back({name, view_sigma_px});
  return static_cast<int>(data_sets.size()) - 1;
}

Weighting* BundleProblem::add_weighting(const std::string& name, int data_set, double sigma0_px) {
  weightings.emplace_back();
  initial_sigma_px.push_back(sigma0_px);
  set_names.push_back(name);
  weighting_data_set.push_back(data_set);
  return &weightings.back();
}

PointSet* BundleProblem::add_set(const camera::Intrinsicsd& cam,
                                 std::vector<Eigen::Vector3d> points,
                                 std::vector<Eigen::Vector2d> pixels, const Weighting* weighting,
                                 int camera) {
  PointSet s;
  s.intrinsics = cam;
  s.points = std::move(points);
  s.pixels = std::move(pixels);
  s.weights.assign(s.points.size(), 1.0);
  s.weighting = weighting;
  s.camera = camera;
  sets.push_back(std::move(s));
  return &sets.back();
}

void BundleProblem::add_pixel_block(PointSet* set, ceres::CostFunction* cost,
                                    std::vector<double*> params) {
  problem.AddResidualBlock(cost, nullptr, params);
  int prior = -1;
  for (const double* p : params) {
    const auto it = prior_of.find(p);
    if (it != prior_of.end()) prior = it->second;
  }
  blocks.push_back({set, cost, std::move(params), prior});
}

void BundleProblem::reserve_corrections(size_t n) {
  if (!corrections.empty()) {
    throw InvalidArgument("bundle: corrections must be reserved before the first is added");
  }
  corrections.reserve(n);
}

CorrectionSpan BundleProblem::add_corrections(size_t n, const BundleOptions& options, int data_set,
                                              const std::vector<std::string>& names) {
  if (corrections.empty() && corrections.capacity() < n) corrections.reserve(n);
  if (corrections.size() + n > corrections.capacity()) {
    // Growing would move the blocks Ceres already holds.
    throw InvalidArgument("bundle: " + std::to_string(corrections.size() + n) +
                          " corrections, room reserved for " +
                          std::to_string(corrections.capacity()));
  }
  const size_t first = corrections.size();
  corrections.resize(first + n, {0.0, 0.0});
  const bool use_corr = options.pan_repeatability_rad > 0 && options.tilt_repeatability_rad > 0;
  if (use_corr) {
    prior.inv_sigma_pan = 1.0 / options.pan_repeatability_rad;
    prior.inv_sigma_tilt = 1.0 / options.tilt_repeatability_rad;
  }
  for (size_t i = 0; i < n; ++i) {
    auto& c = corrections[first + i];
    problem.AddParameterBlock(c.data(), 2);
    if (use_corr) {
      prior_of[c.data()] = static_cast<int>(priors.size());
      priors.emplace_back();
      PriorBlock& pb = priors.back();
      pb.correction = c.data();
      pb.data_set = data_set;
      pb.name = i < names.size() ? names[i] : "view " + std::to_string(i + 1);
      pb.cost = new ceres::AutoDiffCostFunction<CorrectionPrior, 2, 2>(new CorrectionPrior{&prior});
      problem.AddResidualBlock(pb.cost, nullptr, c.data());
      eliminate.push_back(c.data());
    } else {
      problem.SetParameterBlockConstant(c.data());
    }
  }
  return {corrections.data() + first, n};
}

void BundleProblem::name_pose(const double* block, const std::string& name,
                              const std::string& frame) {
  pose_names.emplace_back(block, name, frame);
}

}  // namespace omni::detail
