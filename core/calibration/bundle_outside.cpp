// Outside-in bundle calibration (bundle.hpp).
#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "core/calibration/bundle_detail.hpp"
#include "core/calibration/paper_method.hpp"
#include "core/common/error.hpp"

namespace omni {

void BundleOptions::check() const {
  auto bad = [](const std::string& what) { throw InvalidArgument("BundleOptions: " + what); };
  if (!std::isfinite(pixel_sigma_px)) bad("pixel_sigma_px is not finite");
  if (!(pan_repeatability_rad >= 0) || !(tilt_repeatability_rad >= 0)) {
    bad("repeatabilities must be >= 0");
  }
  if (!(huber_threshold > 0)) bad("huber_threshold must be > 0");
  if (robust_rounds < 0) bad("robust_rounds must be >= 0");
  if (max_iterations < 1) bad("max_iterations must be >= 1");
  if (min_views < 1) bad("min_views must be >= 1");
  if (!(min_range_deg >= 0)) bad("min_range_deg must be >= 0");
  if (!(max_direction_sigma_deg > 0) || !(max_point_sigma_m > 0)) bad("sigma limits must be > 0");
}

Calibration calibrate_bundle_outside_in(const OutsideInData& data, const BundleOptions& options,
                                        BundleReport* report) {
  options.check();
  // Ranges first: the likeliest reason to refuse, before any fitting.
  double pan_lo = 1e300, pan_hi = -1e300, tilt_lo = 1e300, tilt_hi = -1e300;
  std::map<int, size_t> step_index;  // step id -> correction index
  for (const BoardView& v : data.views) {
    pan_lo = std::min(pan_lo, v.pan_reading_rad);
    pan_hi = std::max(pan_hi, v.pan_reading_rad);
    tilt_lo = std::min(tilt_lo, v.tilt_reading_rad);
    tilt_hi = std::max(tilt_hi, v.tilt_reading_rad);
    step_index.emplace(v.step, 0);
  }
  const double pan_range = data.views.empty() ? 0.0 : pan_hi - pan_lo;
  const double tilt_range = data.views.empty() ? 0.0 : tilt_hi - tilt_lo;
  detail::check_observable_ranges("outside-in bundle calibration",
                                  static_cast<int>(step_index.size()), pan_range, tilt_range,
                                  options);

  // Start from the paper method (MATH.md: the seed's fits are the initial guess).
  PaperDiagnostics diag;
  PaperOptions popt;
  popt.min_views_per_axis = std::min(popt.min_views_per_axis, options.min_views);
  popt.min_views_per_axis = std::max(3, popt.min_views_per_axis);
  const Calibration paper = calibrate_paper(data, popt, &diag);
  const int num_cams = static_cast<int>(data.aux_cameras.size());

  detail::ModelBlocks mb(paper.model);
  std::vector<std::array<double, 6>> cam_from_ref(num_cams);
  for (int c = 0; c < num_cams; ++c) {
    cam_from_ref[c] = pose_parameters((diag.ref_from_aux0 * diag.aux0_from_aux[c]).inverse());
  }
  // Board mount from the first view: ref_from_board = (M1·M2)⁻¹ · ref_from_cam_c · c_from_board.
  const BoardView& v0 = data.views.front();
  const Rigid3d c_from_board0 =
      pose_from_points(data.aux_cameras[v0.camera], data.board_points, v0.corners_px);
  std::array<double, 6> ref_from_board = pose_parameters(
      paper.model.ref_from_cam(v0.pan_reading_rad, v0.tilt_reading_rad).inverse() *
      pose_from_parameters(cam_from_ref[v0.camera].data()).inverse() * c_from_board0);
  std::array<double, 6> ref_from_link =
      pose_parameters(pose_from_points(data.main_camera, data.link_points, data.link_in_main_px));
  size_t n_steps = 0;
  for (auto& [step, idx] : step_index) idx = n_steps++;
  std::vector<std::array<double, 2>> corr(n_steps, {0.0, 0.0});

  ceres::Problem::Options po;
  po.manifold_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  const auto est = detail::add_model_blocks(&problem, &mb, options, pan_range, tilt_range);
  detail::Weighting weighting;
  std::vector<detail::PointSet> sets;
  sets.reserve(data.views.size() + 2);
  std::vector<detail::PixelBlock> blocks;
  auto make_set = [&](const PinholeKud& cam, const std::vector<Eigen::Vector3d>& pts,
                      const std::vector<Eigen::Vector2d>& px, int camera) -> detail::PointSet* {
    detail::PointSet s;
    s.k = cam.parameters();
    s.points = pts;
    s.pixels = px;
    s.weights.assign(pts.size(), 1.0);
    s.weighting = &weighting;
    s.camera = camera;
    sets.push_back(std::move(s));
    return &sets.back();
  };
  const bool use_corr = options.pan_repeatability_rad > 0 && options.tilt_repeatability_rad > 0;
  std::vector<double*> eliminate;
  for (size_t i = 0; i < n_steps; ++i) {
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
  }
  for (const BoardView& v : data.views) {
    detail::PointSet* s =
        make_set(data.aux_cameras[v.camera], data.board_points, v.corners_px, v.camera);
    auto* cost = new detail::SetCost<detail::OutsideViewTransform>(
        detail::OutsideViewTransform{v.pan_reading_rad, v.tilt_reading_rad}, s,
        {6, 6, 1, 4, 1, 4, 2, 6, 6});
    std::vector<double*> params{mb.axis1,
                                mb.axis2,
                                mb.scale1,
                                mb.harm1,
                                mb.scale2,
                                mb.harm2,
                                corr[step_index[v.step]].data(),
                                cam_from_ref[v.camera].data(),
                                ref_from_board.data()};
    problem.AddResidualBlock(cost, nullptr, params);
    blocks.push_back({s, cost, params});
  }
  {  // The link: main camera (= R) and the link aux camera see the fixed target at zero.
    detail::PointSet* sm = make_set(data.main_camera, data.link_points, data.link_in_main_px, -1);
    auto* cm = new ceres::AutoDiffCostFunction<detail::MainStaticViewCost, ceres::DYNAMIC, 6>(
        new detail::MainStaticViewCost{sm}, static_cast<int>(2 * sm->points.size()));
    problem.AddResidualBlock(cm, nullptr, ref_from_link.data());
    blocks.push_back({sm, cm, {ref_from_link.data()}});
    detail::PointSet* sa = make_set(data.aux_cameras[data.link_camera], data.link_points,
                                    data.link_in_aux_px, data.link_camera);
    auto* ca = new ceres::AutoDiffCostFunction<detail::StaticViewCost, ceres::DYNAMIC, 6, 6>(
        new detail::StaticViewCost{sa}, static_cast<int>(2 * sa->points.size()));
    std::vector<double*> pa{cam_from_ref[data.link_camera].data(), ref_from_link.data()};
    problem.AddResidualBlock(ca, nullptr, pa);
    blocks.push_back({sa, ca, pa});
  }

  Calibration out;
  // σ to start from: the PnP residuals of the paper method, corrected for PnP's 6 unknowns.
  const double n_board = static_cast<double>(2 * data.board_points.size());
  const double sigma0 = paper.residuals.rms_px * std::sqrt(n_board / (n_board - 6.0));
  detail::solve_robust(&problem, blocks, sigma0, &weighting, eliminate, options, num_cams,
                       &out.residuals, report);
  detail::finish_calibration(&problem, mb, est, corr, options, "bundle_outside", &out, report);
  if (report) {
    report->cam_from_ref.clear();
    for (const auto& c : cam_from_ref)
      report->cam_from_ref.push_back(pose_from_parameters(c.data()));
    report->ref_from_board = pose_from_parameters(ref_from_board.data());
  }
  return out;
}

}  // namespace omni
