// Inside-out bundle calibration (bundle.hpp), with its initialisation from screw axes.
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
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

// The component-wise median of lines oriented alike: robust to the few screws of view pairs that
// show different targets (identical targets confused).
AxisLine median_line(const std::vector<AxisLine>& lines) {
  Eigen::Vector3d n, o;
  std::vector<double> v(lines.size());
  for (int k = 0; k < 3; ++k) {
    for (size_t i = 0; i < lines.size(); ++i) v[i] = lines[i].direction[k];
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    n[k] = v[v.size() / 2];
    for (size_t i = 0; i < lines.size(); ++i) v[i] = lines[i].point[k];
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    o[k] = v[v.size() / 2];
  }
  return AxisLine::make(n, o);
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
  m.axis2 = median_line(a2);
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
  m.axis1 = median_line(a1);
  return m;
}

}  // namespace

namespace detail {

ReadingRange inside_out_range(const InsideOutData& data) {
  data.camera.check();
  const int n_targets = static_cast<int>(data.targets.size());
  ReadingRange r;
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
    r.add(v.pan_reading_rad, v.tilt_reading_rad);
  }
  return r;
}

InsideOutFrames inside_out_frames(const InsideOutData& data) {
  InsideOutFrames out;
  out.of_view.resize(data.views.size());
  std::map<std::string, size_t> first_view;  // frame name -> its first view
  for (size_t i = 0; i < data.views.size(); ++i) {
    const TargetView& v = data.views[i];
    if (v.frame.empty()) {
      out.of_view[i] = out.names.size();
      out.names.push_back("view " + std::to_string(i + 1));
      continue;
    }
    const auto [it, added] = first_view.emplace(v.frame, i);
    if (added) {
      out.of_view[i] = out.names.size();
      out.names.push_back("frame " + v.frame);
      continue;
    }
    const TargetView& f = data.views[it->second];
    if (f.pan_reading_rad != v.pan_reading_rad || f.tilt_reading_rad != v.tilt_reading_rad) {
      throw InvalidArgument("inside-out view " + std::to_string(i) + " (frame " + v.frame +
                            "): its readings differ from those of the frame's view " +
                            std::to_string(it->second));
    }
    out.of_view[i] = out.of_view[it->second];
  }
  return out;
}

InsideOutStart inside_out_start(const InsideOutData& data) {
  InsideOutStart s;
  s.frames = inside_out_frames(data);
  s.cam_from_target.resize(data.views.size());
  s.view_points.resize(data.views.size());
  double pnp_sq = 0, pnp_dof = 0;
  for (size_t i = 0; i < data.views.size(); ++i) {
    const TargetView& v = data.views[i];
    for (int id : v.point_ids) s.view_points[i].push_back(data.targets[v.target][id]);
    double rms = 0;
    s.cam_from_target[i] = pose_from_points(data.camera, s.view_points[i], v.points_px, &rms);
    pnp_sq += rms * rms * 2.0 * v.points_px.size();
    pnp_dof += 2.0 * v.points_px.size() - 6.0;
  }
  s.sigma0_px = pnp_dof > 0 ? std::sqrt(pnp_sq / pnp_dof) : 0.1;
  return s;
}

void add_inside_out(BundleProblem* bp, const InsideOutData& data, const InsideOutStart& start,
                    const BundleOptions& options, int camera, InsideOutBlocks* nb) {
  const TwoAxisModel model = bp->model.model();
  const size_t n_targets = data.targets.size();
  // Each target's pose from its views through the start model: the view whose implied pose is
  // nearest the others (by the median distance; a view of another target lies far from all).
  nb->ref_from_target.assign(n_targets, {0, 0, 0, 0, 0, 0});
  std::vector<std::vector<Rigid3d>> implied(n_targets);
  for (size_t i = 0; i < data.views.size(); ++i) {
    const TargetView& v = data.views[i];
    implied[v.target].push_back(model.ref_from_cam_readings(v.pan_reading_rad, v.tilt_reading_rad) *
                                start.cam_from_target[i]);
  }
  for (size_t j = 0; j < n_targets; ++j) {
    const std::vector<Rigid3d>& c = implied[j];
    if (c.empty()) continue;
    size_t best = 0;
    double best_d = std::numeric_limits<double>::infinity();
    std::vector<double> d(c.size());
    for (size_t a = 0; a < c.size(); ++a) {
      for (size_t b = 0; b < c.size(); ++b) {
        const Eigen::AngleAxisd rot(c[a].linear().transpose() * c[b].linear());
        d[b] = (c[a].translation() - c[b].translation()).norm() + std::abs(rot.angle());
      }
      std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
      if (d[d.size() / 2] < best_d) best_d = d[d.size() / 2], best = a;
    }
    nb->ref_from_target[j] = pose_parameters(c[best]);
  }
  const int set = bp->add_data_set("inside-out", start.sigma0_px);
  nb->corrections =
      bp->add_corrections(start.frames.names.size(), options, set, start.frames.names);
  bp->num_cameras = std::max(bp->num_cameras, camera + 1);
  for (size_t j = 0; j < n_targets; ++j) {
    bp->name_pose(nb->ref_from_target[j].data(), "static target " + std::to_string(j + 1), "R");
  }
  const Weighting* w = bp->add_weighting("inside-out main", set, start.sigma0_px);
  ModelBlocks& mb = bp->model;
  for (size_t i = 0; i < data.views.size(); ++i) {
    const TargetView& v = data.views[i];
    PointSet* s = bp->add_set(data.camera, start.view_points[i], v.points_px, w, camera);
    auto* cost = new SetCost<InsideViewTransform>(
        InsideViewTransform{v.pan_reading_rad, v.tilt_reading_rad}, s, {6, 6, 1, 4, 1, 4, 2, 6});
    std::vector<double*> params = mb.ordered();
    params.insert(params.end(), {nb->corrections[start.frames.of_view[i]].data(),
                                 nb->ref_from_target[v.target].data()});
    bp->add_pixel_block(s, cost, std::move(params));
  }
}

void report_poses(const InsideOutBlocks& nb, BundleReport* report) {
  if (!report) return;
  report->ref_from_target.clear();
  for (const auto& t : nb.ref_from_target)
    report->ref_from_target.push_back(pose_from_parameters(t.data()));
}

}  // namespace detail

Calibration calibrate_bundle_inside_out(const InsideOutData& data, const BundleOptions& options,
                                        const TwoAxisModel* initial, BundleReport* report) {
  options.check();
  const ReadingRange range = detail::inside_out_range(data);
  detail::check_observable_ranges("inside-out bundle calibration",
                                  static_cast<int>(data.views.size()), range.pan_span_rad(),
                                  range.tilt_span_rad(), options);
  // Per-view PnP (initialisation of the axes and the target poses).
  const detail::InsideOutStart start = detail::inside_out_start(data);
  return detail::solve_layout<detail::InsideOutBlocks>(
      initial ? *initial : initial_from_screws(data, start.cam_from_target), range, options,
      "bundle_inside", report, [&](detail::BundleProblem* bp, detail::InsideOutBlocks* nb) {
        detail::add_inside_out(bp, data, start, options, 0, nb);
      });
}

}  // namespace omni
