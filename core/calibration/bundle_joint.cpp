// Joint bundle calibration (bundle.hpp): the outside-in and the inside-out layouts added to one
// problem that shares the model blocks.
#include "core/calibration/bundle_detail.hpp"
#include "core/common/error.hpp"

namespace omni {

Calibration calibrate_bundle_joint(const OutsideInData& outside, const InsideOutData& inside,
                                   const BundleOptions& options, BundleReport* report) {
  options.check();
  // Each data set must at least be well-formed; observability is judged on their union (the
  // inside-out data alone need not show both axes turning: the outside-in sweeps do).
  int steps = 0;
  ReadingRange range = detail::outside_in_range(outside, &steps);
  range.merge(detail::inside_out_range(inside));
  detail::check_observable_ranges("joint bundle calibration",
                                  steps + static_cast<int>(inside.views.size()),
                                  range.pan_span_rad(), range.tilt_span_rad(), options);
  // Start: the paper method on the outside-in data (its axes are ≈ 1 mm off through the link,
  // close enough; the inside-out screw axes would give no aux extrinsics).
  const detail::OutsideInStart out_start = detail::outside_in_start(outside, options);
  const detail::InsideOutStart in_start = detail::inside_out_start(inside);
  detail::BundleProblem bp(out_start.paper.model, range, options);
  // Both data sets' corrections in one array (BundleProblem::corrections): outside-in first.
  bp.reserve_corrections(static_cast<size_t>(steps) + in_start.frames.names.size());
  detail::OutsideInBlocks ob;
  detail::add_outside_in(&bp, outside, out_start, options, 0, &ob);
  detail::InsideOutBlocks ib;
  detail::add_inside_out(&bp, inside, in_start, options,
                         static_cast<int>(outside.aux_cameras.size()), &ib);

  Calibration out = detail::solve_bundle(&bp, options, "bundle_joint", report);
  detail::report_poses(ob, report);
  detail::report_poses(ib, report);
  return out;
}

}  // namespace omni
