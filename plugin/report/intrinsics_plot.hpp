// The picture a person checks before trusting an intrinsics calibration (`omnimeter calibrate
// intrinsics --plot FILE.svg`, docs/calibration.md "The residual plot"): one SVG with a panel per
// image, each point drawn where it was detected with its reprojection residual as an arrow scaled
// by a stated factor, and the radial distortion curve of the fitted model up to the image corner,
// marked with the largest radius of the data and the monotonic radius.
//
// Radii are in pixels along u from the principal point: px·|x_d| with x_d = ((u − u0)/px,
// (v − v0)/py), the convention of KduFit::monotonic_radius_px (core/camera/kdu_fit.hpp).
#pragma once

#include <string>
#include <vector>

namespace omni {
// core/calibration/intrinsics.hpp; declared here so that omni_report links omni_calibration
// privately, as docs/architecture.md has it.
struct IntrinsicsView;
struct IntrinsicsResult;
}  // namespace omni

namespace omni::report {

struct IntrinsicsPlotOptions {
  /// Arrows are the residual times this; 0: chosen so that the largest residual is drawn about
  /// 1/25 of the image width long, rounded down to 1, 2 or 5·10^k.
  double residual_scale = 0;
};

/// The residual arrow's scale the plot uses for `result` (options.residual_scale if set).
double residual_plot_scale(const std::vector<IntrinsicsView>& views, const IntrinsicsResult& result,
                           const IntrinsicsPlotOptions& options = {});

/// The SVG document. `views` are the calibrated views in the result's order (for circle views the
/// plot draws the bias-corrected centres the fit used, result.corrected_pixels). Every residual
/// is one <line class="residual">, every image's label one <text class="image-label">.
/// InvalidArgument if the views and the result's poses differ in number.
std::string intrinsics_plot_svg(const std::vector<IntrinsicsView>& views,
                                const IntrinsicsResult& result,
                                const IntrinsicsPlotOptions& options = {});

/// Writes intrinsics_plot_svg to `path` atomically (io::write_file_atomic): a bad path throws
/// omni::Error naming it and leaves no file.
void write_intrinsics_plot(const std::string& path, const std::vector<IntrinsicsView>& views,
                           const IntrinsicsResult& result,
                           const IntrinsicsPlotOptions& options = {});

}  // namespace omni::report
