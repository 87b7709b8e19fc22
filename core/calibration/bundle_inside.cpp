// Inside-out bundle calibration (bundle.hpp), with its initialisation from screw axes.
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/calibration/bundle_detail.hpp"
#include "core/calibration/paper_method.hpp"
#include "core/common/error.hpp"

namespace omni {
namespace {

constexpr double kSameReadingRad = 0.01 * M_PI / 180.0;
constexpr double kMinTurnRad = 1.0 * M_PI / 180.0;

// The screw axis of a rigid motion that is a rotation about a line, oriented so that the turn
// is `turn_sign`·|angle|. Returns false for a turn below kMinTurnRad.
bool screw_axis(const Rigid3d& m, double turn_sign, AxisLine* line) {
  const Eigen::AngleAxisd aa(m.linear());
  if (std::abs(aa.angle()) < kMinTurnRad) return false;
  Eigen::Vector3d n = aa.axis();
  if (aa.angle() * turn_sign < 0) n = -n;
  // (I − R)·o = t, minimum-norm least squares (I − R has rank 2).
  const Eigen::Matrix3d a = Eigen::Matrix3d::Identity() - m.linear();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(a, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Vector3d inv_s = Eigen::Vector3d::Zero();
  for (int i = 0; i < 2; ++i) inv_s[i] = 1.0 / svd.singularValues()[i];
  const Eigen::Vector3d o =
      svd.matrixV() * inv_s.asDiagonal() * svd.matrixU().transpose() * m.translation();
  *line = AxisLine::make(n, o);
  return true;
}

AxisLine mean_line(const std::vector<AxisLine>& lines) {
  Eigen::Vector3d n = Eigen::Vector3d::Zero(), o = Eigen::Vector3d::Zero();
  for (const auto& l : lines) {
    n += l.direction;
    o += l.point;
  }
  return AxisLine::make(n, o / static_cast<double>(lines.size()));
}

// Initial axes from pairs of views of one target that differ in one reading only:
//   equal pan:  cam_k_from_cam_i = M2(β_i − β_k)                  (axis 2 in R directly)
//   equal tilt: cam_k_from_cam_i = M2(β)⁻¹·M1(α_i − α_k)·M2(β)     (axis 1 seen through M2(β))
TwoAxisModel initial_from_screws(const InsideOutData& data,
                                 const std::vector<Rigid3d>& cam_from_target) {
  std::vector<AxisLine> a2;
  std::vector<std::pair<size_t, size_t>> pan_pairs;
  const size_t n = data.views.size();
  for (size_t i = 0; i < n; ++i) {
    // pair each view with the view of the same target that differs most in the other reading
    size_t best2 = n, best1 = n;
    double d2 = 0, d1 = 0;
    for (size_t k = 0; k < n; ++k) {
      const TargetView& vi = data.views[i];
      const TargetView& vk = data.views[k];
      if (k == i || vi.target != vk.target) continue;
      if (std::abs(vi.pan_reading_rad - vk.pan_reading_rad) < kSameReadingRad) {
        const double d = std::abs(vi.tilt_reading_rad - vk.tilt_reading_rad);
        if (d > d2) d2 = d, best2 = k;
      }
      if (std::abs(vi.tilt_reading_rad - vk.tilt_reading_rad) < kSameReadingRad) {
        const double d = std::abs(vi.pan_reading_rad - vk.pan_reading_rad);
        if (d > d1) d1 = d, best1 = k;
      }
    }
    if (best2 < n) {
      AxisLine l;
      const double sign = data.views[i].tilt_reading_rad - data.views[best2].tilt_reading_rad;
      if (screw_axis(cam_from_target[best2] * cam_from_target[i].inverse(), sign, &l)) {
        a2.push_back(l);
      }
    }
    if (best1 < n) pan_pairs.emplace_back(i, best1);
  }
  if (a2.empty() || pan_pairs.empty()) {
    throw CalibrationError(
        "inside-out bundle calibration: no initial model given and no two views of one target "
        "differ in pan only and in tilt only (needed to initialise the axes)");
  }
  TwoAxisModel m;
  m.axis2 = mean_line(a2);
  std::vector<AxisLine> a1;
  for (const auto& [i, k] : pan_pairs) {
    AxisLine l;
    const double sign = data.views[i].pan_reading_rad - data.views[k].pan_reading_rad;
    if (screw_axis(cam_from_target[k] * cam_from_target[i].inverse(), sign, &l)) {
      a1.push_back(l.transformed(m.axis2.motion(data.views[i].tilt_reading_rad)));
    }
  }
  if (a1.empty()) {
    throw CalibrationError("inside-out bundle calibration: pan pairs turn less than 1 deg");
  }
  m.axis1 = mean_line(a1);
  return m;
}

}  // namespace

Calibration calibrate_bundle_inside_out(const InsideOutData& data, const BundleOptions& options,
                                        const TwoAxisModel* initial, BundleReport* report) {
  options.check();
  data.camera.validate();
  const int n_targets = static_cast<int>(data.targets.size());
  double pan_lo = 1e300, pan_hi = -1e300, tilt_lo = 1e300, tilt_hi = -1e300;
  for (size_t i = 0; i < data.views.size(); ++i) {
    const TargetView& v = data.views[i];
    if (v.target < 0 || v.target >= n_targets) {
      throw InvalidArgument("inside-out view " + std::to_string(i) + ": target " +
                            std::to_string(v.target) + " does not exist");
    }
    if (v.point_ids.size() != v.points_px.size()) {
      throw InvalidArgument("inside-out view " + std::to_string(i) +
                            ": point ids and pixels differ in number");
    }
    for (int id : v.point_ids) {
      if (id < 0 || id >= static_cast<int>(data.targets[v.target].size())) {
        throw InvalidArgument("inside-out view " + std::to_string(i) + ": point id " +
                              std::to_string(id) + " out of range");
      }
    }
    if (!std::isfinite(v.pan_reading_rad) || !std::isfinite(v.tilt_reading_rad)) {
      throw InvalidArgument("inside-out view " + std::to_string(i) + ": non-finite reading");
    }
    pan_lo = std::min(pan_lo, v.pan_reading_rad);
    pan_hi = std::max(pan_hi, v.pan_reading_rad);
    tilt_lo = std::min(tilt_lo, v.tilt_reading_rad);
    tilt_hi = std::max(tilt_hi, v.tilt_reading_rad);
  }
  const double pan_range = data.views.empty() ? 0.0 : pan_hi - pan_lo;
  const double tilt_range = data.views.empty() ? 0.0 : tilt_hi - tilt_lo;
  detail::check_observable_ranges("inside-out bundle calibration",
                                  static_cast<int>(data.views.size()), pan_range, tilt_range,
                                  options);

  // Per-view PnP (initialisation of the axes and the target poses).
  std::vector<Rigid3d> cam_from_target(data.views.size());
  std::vector<std::vector<Eigen::Vector3d>> view_points(data.views.size());
  double pnp_sq = 0, pnp_dof = 0;
  for (size_t i = 0; i < data.views.size(); ++i) {
    const TargetView& v = data.views[i];
    for (int id : v.point_ids) view_points[i].push_back(data.targets[v.target][id]);
    double rms = 0;
    cam_from_target[i] = pose_from_points(data.camera, view_points[i], v.points_px, &rms);
    pnp_sq += rms * rms * 2.0 * v.points_px.size();
    pnp_dof += 2.0 * v.points_px.size() - 6.0;
  }
  const double sigma0 = pnp_dof > 0 ? std::sqrt(pnp_sq / pnp_dof) : 0.1;
  const TwoAxisModel start = initial ? *initial : initial_from_screws(data, cam_from_target);
  std::vector<std::array<double, 6>> ref_from_target(n_targets);
  std::vector<bool> seen(n_targets, false);
  for (size_t i = 0; i < data.views.size(); ++i) {
    const TargetView& v = data.views[i];
    if (seen[v.target]) continue;
    seen[v.target] = true;
    ref_from_target[v.target] = pose_parameters(
        start.ref_from_cam_readings(v.pan_reading_rad, v.tilt_reading_rad) * cam_from_target[i]);
  }

  detail::ModelBlocks mb(start);
  ceres::Problem::Options po;
  po.manifold_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  const auto est = detail::add_model_blocks(&problem, &mb, options, pan_range, tilt_range);
  detail::Weighting weighting;
  std::vector<detail::PointSet> sets(data.views.size());
  std::vector<detail::PixelBlock> blocks;
  std::vector<std::array<double, 2>> corr(data.views.size(), {0.0, 0.0});
  const bool use_corr = options.pan_repeatability_rad > 0 && options.tilt_repeatability_rad > 0;
  std::vector<double*> eliminate;
  for (size_t i = 0; i < data.views.size(); ++i) {
    const TargetView& v = data.views[i];
    detail::PointSet& s = sets[i];
    s.k = data.camera.parameters();
    s.points = view_points[i];
    s.pixels = v.points_px;
    s.weights.assign(s.points.size(), 1.0);
    s.weighting = &weighting;
    s.camera = 0;
    problem.AddParameterBlock(corr[i].data(), 2);
    if (use_corr) {
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<detail::CorrectionPrior, 2, 2>(
              new detail::CorrectionPrior{1.0 / options.pan_repeatability_rad,
                                          1.0 / options.tilt_repeatability_rad}),
          nullptr, corr[i].data());
      eliminate.push_back(corr[i].data());
    } else {
      problem.SetParameterBlockConstant(corr[i].data());
    }
    auto* cost = new detail::SetCost<detail::InsideViewTransform>(
        detail::InsideViewTransform{v.pan_reading_rad, v.tilt_reading_rad}, &s,
        {6, 6, 1, 4, 1, 4, 2, 6});
    std::vector<double*> params{
        mb.axis1,  mb.axis2, mb.scale1,      mb.harm1,
        mb.scale2, mb.harm2, corr[i].data(), ref_from_target[v.target].data()};
    problem.AddResidualBlock(cost, nullptr, params);
    blocks.push_back({&s, cost, params});
  }

  Calibration out;
  detail::solve_robust(&problem, blocks, sigma0, &weighting, eliminate, options, 1, &out.residuals,
                       report);
  detail::finish_calibration(&problem, mb, est, corr, options, "bundle_inside", &out, report);
  if (report) {
    report->ref_from_target.clear();
    for (const auto& t : ref_from_target)
      report->ref_from_target.push_back(pose_from_parameters(t.data()));
  }
  return out;
}

}  // namespace omni
