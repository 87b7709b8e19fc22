// Outside-in bundle calibration (bundle.hpp).
#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <sstream>

#include "core/calibration/bundle_detail.hpp"
#include "core/calibration/paper_method.hpp"
#include "core/common/error.hpp"

namespace omni {

void BundleOptions::check() const {
  auto bad = [](const std::string& what) { throw InvalidArgument("BundleOptions: " + what); };
  if (!std::isfinite(pixel_sigma_px)) bad("pixel_sigma_px is not finite");
  if (!(pan_repeatability_rad >= 0) || !(tilt_repeatability_rad >= 0) ||
      !std::isfinite(pan_repeatability_rad) || !std::isfinite(tilt_repeatability_rad)) {
    bad("repeatabilities must be finite and >= 0");
  }
  if (estimate_repeatability && (pan_repeatability_rad == 0) != (tilt_repeatability_rad == 0)) {
    bad("an estimated repeatability needs a start value > 0 on both axes");
  }
  if (!(huber_threshold > 0)) bad("huber_threshold must be > 0");
  if (max_rounds < 1) bad("max_rounds must be >= 1");
  if (!(noise_tolerance > 0)) bad("noise_tolerance must be > 0");
  if (max_iterations < 1) bad("max_iterations must be >= 1");
  if (num_threads < 1) bad("num_threads must be >= 1");
  if (min_views < 1) bad("min_views must be >= 1");
  if (!(min_range_deg >= 0)) bad("min_range_deg must be >= 0");
  if (!(harmonic_bound_rad >= 0) || !std::isfinite(harmonic_bound_rad)) {
    bad("harmonic_bound_rad must be finite and >= 0");
  }
  quality.check();
}

namespace detail {

ReadingRange outside_in_range(const OutsideInData& data, int* steps) {
  ReadingRange r;
  std::set<int> ids;
  for (const BoardView& v : data.views) {
    r.add(v.pan_reading_rad, v.tilt_reading_rad);
    ids.insert(v.step);
  }
  if (steps) *steps = static_cast<int>(ids.size());
  return r;
}

OutsideInStart outside_in_start(const OutsideInData& data, const BundleOptions& options) {
  // The seed's fits are the initial guess (docs/calibration.md "Bundle calibration").
  OutsideInStart s;
  PaperOptions popt;
  popt.min_views_per_axis = std::min(popt.min_views_per_axis, options.min_views);
  popt.min_views_per_axis = std::max(3, popt.min_views_per_axis);
  s.paper = calibrate_paper(data, popt, &s.diag);
  // σ to start from: the PnP residuals of the paper method, corrected for PnP's 6 unknowns.
  const double n_board = static_cast<double>(2 * data.board_points.size());
  s.sigma0_px = s.paper.residuals.rms_px * std::sqrt(n_board / (n_board - 6.0));
  return s;
}

void add_outside_in(BundleProblem* bp, const OutsideInData& data, const OutsideInStart& start,
                    const BundleOptions& options, int first_camera, OutsideInBlocks* nb) {
  const int num_cams = static_cast<int>(data.aux_cameras.size());
  const TwoAxisModel model = bp->model.model();
  nb->cam_from_ref.resize(num_cams);
  for (int c = 0; c < num_cams; ++c) {
    nb->cam_from_ref[c] =
        pose_parameters((start.diag.ref_from_aux0 * start.diag.aux0_from_aux[c]).inverse());
  }
  // Board mount from the first view: ref_from_board = (M1·M2)⁻¹ · ref_from_cam_c · c_from_board.
  const BoardView& v0 = data.views.front();
  const Rigid3d c_from_board0 =
      pose_from_points(data.aux_cameras[v0.camera], data.board_points, v0.corners_px);
  nb->ref_from_board = pose_parameters(
      model.ref_from_cam(v0.pan_reading_rad, v0.tilt_reading_rad).inverse() *
      pose_from_parameters(nb->cam_from_ref[v0.camera].data()).inverse() * c_from_board0);
  nb->ref_from_link =
      pose_parameters(pose_from_points(data.main_camera, data.link_points, data.link_in_main_px));
  std::map<int, size_t> step_index;  // step id -> correction index
  for (const BoardView& v : data.views) step_index.emplace(v.step, 0);
  size_t n_steps = 0;
  for (auto& [step, idx] : step_index) idx = n_steps++;
  const int set = bp->add_data_set("outside-in", start.sigma0_px);
  std::vector<std::string> names(n_steps);
  for (const auto& [step, idx] : step_index) names[idx] = "step " + std::to_string(step);
  nb->corrections = bp->add_corrections(n_steps, options, set, names);
  bp->num_cameras = std::max(bp->num_cameras, first_camera + num_cams);

  for (int c = 0; c < num_cams; ++c) {
    bp->name_pose(nb->cam_from_ref[c].data(), "aux" + std::to_string(c + 1) + " camera pose",
                  "aux" + std::to_string(c + 1));
  }
  bp->name_pose(nb->ref_from_board.data(), "board mount", "R");
  bp->name_pose(nb->ref_from_link.data(), "link target", "R");
  // One pixel σ per aux camera (board corners) and one per camera of the link view (dots).
  std::vector<const Weighting*> w(num_cams);
  for (int c = 0; c < num_cams; ++c) {
    w[c] = bp->add_weighting("outside-in aux" + std::to_string(c + 1), set, start.sigma0_px);
  }
  ModelBlocks& mb = bp->model;
  for (const BoardView& v : data.views) {
    PointSet* s = bp->add_set(data.aux_cameras[v.camera], data.board_points, v.corners_px,
                              w[v.camera], first_camera + v.camera);
    auto* cost = new SetCost<OutsideViewTransform>(
        OutsideViewTransform{v.pan_reading_rad, v.tilt_reading_rad}, s,
        {6, 6, 1, 4, 1, 4, 2, 6, 6});
    std::vector<double*> params = mb.ordered();
    params.insert(params.end(), {nb->corrections[step_index[v.step]].data(),
                                 nb->cam_from_ref[v.camera].data(), nb->ref_from_board.data()});
    bp->add_pixel_block(s, cost, std::move(params));
  }
  {  // The link: main camera (= R) and the link aux camera see the fixed target at zero.
    const Weighting* wm = bp->add_weighting("outside-in link main", set, start.sigma0_px);
    const Weighting* wa = bp->add_weighting(
        "outside-in link aux" + std::to_string(data.link_camera + 1), set, start.sigma0_px);
    PointSet* sm = bp->add_set(data.main_camera, data.link_points, data.link_in_main_px, wm, -1);
    auto* cm = new ceres::AutoDiffCostFunction<MainStaticViewCost, ceres::DYNAMIC, 6>(
        new MainStaticViewCost{sm}, static_cast<int>(2 * sm->points.size()));
    bp->add_pixel_block(sm, cm, {nb->ref_from_link.data()});
    PointSet* sa = bp->add_set(data.aux_cameras[data.link_camera], data.link_points,
                               data.link_in_aux_px, wa, first_camera + data.link_camera);
    auto* ca = new ceres::AutoDiffCostFunction<StaticViewCost, ceres::DYNAMIC, 6, 6>(
        new StaticViewCost{sa}, static_cast<int>(2 * sa->points.size()));
    bp->add_pixel_block(sa, ca,
                        {nb->cam_from_ref[data.link_camera].data(), nb->ref_from_link.data()});
  }
}

void report_poses(const OutsideInBlocks& nb, BundleReport* report) {
  if (!report) return;
  report->cam_from_ref.clear();
  for (const auto& c : nb.cam_from_ref)
    report->cam_from_ref.push_back(pose_from_parameters(c.data()));
  report->ref_from_board = pose_from_parameters(nb.ref_from_board.data());
}

}  // namespace detail

Calibration calibrate_bundle_outside_in(const OutsideInData& data, const BundleOptions& options,
                                        BundleReport* report) {
  options.check();
  // Ranges first: the likeliest reason to refuse, before any fitting.
  int steps = 0;
  const ReadingRange range = detail::outside_in_range(data, &steps);
  detail::check_observable_ranges("outside-in bundle calibration", steps, range.pan_span_rad(),
                                  range.tilt_span_rad(), options);
  const detail::OutsideInStart start = detail::outside_in_start(data, options);
  return detail::solve_layout<detail::OutsideInBlocks>(
      start.paper.model, range, options, "bundle_outside", report,
      [&](detail::BundleProblem* bp, detail::OutsideInBlocks* nb) {
        detail::add_outside_in(bp, data, start, options, 0, nb);
      });
}

}  // namespace omni
