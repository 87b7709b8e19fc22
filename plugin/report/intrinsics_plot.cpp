#include "plugin/report/intrinsics_plot.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/calibration/intrinsics.hpp"
#include "core/common/error.hpp"
#include "core/io/atomic_file.hpp"
#include "plugin/report/svg_plot.hpp"

namespace omni::report {
namespace {

// The largest 1, 2 or 5·10^k not above v (v > 0).
double nice_floor(double v) {
  const double mag = std::pow(10.0, std::floor(std::log10(v)));
  for (double m : {5.0, 2.0, 1.0}) {
    if (m * mag <= v * (1 + 1e-12)) return m * mag;
  }
  return mag;
}

// The pixels the last fit used: circle views' centres corrected for perspective bias.
const std::vector<Eigen::Vector2d>& fitted_pixels(const std::vector<IntrinsicsView>& views,
                                                  const IntrinsicsResult& r, size_t v) {
  if (v < r.corrected_pixels.size() && r.corrected_pixels[v].size() == views[v].pixels.size()) {
    return r.corrected_pixels[v];
  }
  return views[v].pixels;
}

// Reprojection minus detection, per point of view v [px].
std::vector<Eigen::Vector2d> residuals(const std::vector<IntrinsicsView>& views,
                                       const IntrinsicsResult& r, size_t v) {
  const std::vector<Eigen::Vector2d>& px = fitted_pixels(views, r, v);
  std::vector<Eigen::Vector2d> out;
  for (size_t p = 0; p < views[v].points.size() && p < px.size(); ++p) {
    out.push_back(r.camera.project(r.cam_from_board[v] * views[v].points[p]) - px[p]);
  }
  return out;
}

void check_sizes(const std::vector<IntrinsicsView>& views, const IntrinsicsResult& r) {
  if (views.size() != r.cam_from_board.size()) {
    throw InvalidArgument("intrinsics plot: " + std::to_string(views.size()) + " views but " +
                          std::to_string(r.cam_from_board.size()) + " poses");
  }
}

// The radius convention of the plot (file comment): px·|x_d|.
double radius_px(const camera::Intrinsicsd& c, const Eigen::Vector2d& uv) {
  return c.px * std::hypot((uv.x() - c.u0) / c.px, (uv.y() - c.v0) / c.py);
}

std::string base_name(const std::string& path) {
  const size_t slash = path.rfind('/');
  std::string b = slash == std::string::npos ? path : path.substr(slash + 1);
  // Long names are cut at the front, where folders' names repeat; the full one is the tooltip.
  if (b.size() > 36) b = "..." + b.substr(b.size() - 33);
  return b;
}

// The radial distortion curve (SvgPlot), up to the image corner.
std::string radial_plot(const std::vector<IntrinsicsView>& views, const IntrinsicsResult& r,
                        double width_units) {
  const camera::Intrinsicsd& c = r.camera;
  const double w = r.width, h = r.height;
  double corner = 0;
  for (const Eigen::Vector2d& uv : {Eigen::Vector2d(0, 0), Eigen::Vector2d(w, 0),
                                    Eigen::Vector2d(0, h), Eigen::Vector2d(w, h)}) {
    corner = std::max(corner, radius_px(c, uv));
  }
  double observed = 0;
  for (size_t v = 0; v < views.size(); ++v)
    for (const Eigen::Vector2d& uv : fitted_pixels(views, r, v)) {
      observed = std::max(observed, radius_px(c, uv));
    }
  const double mono = r.kdu_fit.monotonic_radius_px;
  // Beyond the monotonic radius no ray images: the curve stops there.
  const double end = std::min(corner, std::isfinite(mono) ? mono : corner);
  std::vector<std::pair<double, double>> curve;
  double lo = 0, hi = 0;
  const int n = 200;
  for (int i = 0; i <= n; ++i) {
    const double rho = end * i / n;
    // Distorted radius rho along u; its undistorted radius from the model's exact inverse.
    const Eigen::Vector2d xy = c.normalised_from_pixel(Eigen::Vector2d(c.u0 + rho, c.v0));
    if (!std::isfinite(xy.x())) break;
    const double d = rho - c.px * xy.x();
    curve.emplace_back(rho, d);
    lo = std::min(lo, d);
    hi = std::max(hi, d);
  }
  if (hi - lo <= 0) lo = -1, hi = 1;
  const double pad = 0.08 * (hi - lo);
  lo -= pad;
  hi += pad;
  std::string title = fmt::format("radial distortion of the fitted model (kud = {:.5g})", c.kud);
  if (!std::isfinite(mono)) {
    title += ", monotonic over the whole image (kud >= 0)";
  } else if (mono > corner) {
    title += fmt::format(", monotonic out to {:.1f} px (beyond the image corner)", mono);
  }
  SvgPlot plot(title, "radius from the principal point [px along u], up to the image corner",
               "distorted - undistorted [px]");
  plot.set_x_range(0, corner);
  plot.set_y_range(lo, hi);
  plot.line(curve, "#1f5fa8", "fitted model: radial displacement");
  plot.line({{observed, lo}, {observed, hi}}, "#2a9d4b",
            fmt::format("largest radius observed: {:.1f} px", observed), true);
  if (std::isfinite(mono) && mono <= corner) {
    plot.line({{mono, lo}, {mono, hi}}, "#c0392b",
              fmt::format("monotonic radius: {:.1f} px (folds beyond)", mono), true);
  }
  return plot.render(static_cast<int>(width_units), 300);
}

}  // namespace

double residual_plot_scale(const std::vector<IntrinsicsView>& views, const IntrinsicsResult& result,
                           const IntrinsicsPlotOptions& options) {
  if (options.residual_scale > 0) return options.residual_scale;
  check_sizes(views, result);
  double largest = 0;
  for (size_t v = 0; v < views.size(); ++v)
    for (const Eigen::Vector2d& e : residuals(views, result, v))
      largest = std::max(largest, e.norm());
  if (!(largest > 0) || !std::isfinite(largest)) return 1;
  const double width = result.width > 0 ? result.width : 640;
  return nice_floor(width / 25 / largest);
}

std::string intrinsics_plot_svg(const std::vector<IntrinsicsView>& views, const IntrinsicsResult& r,
                                const IntrinsicsPlotOptions& options) {
  check_sizes(views, r);
  const double scale = residual_plot_scale(views, r, options);
  const double img_w = r.width > 0 ? r.width : 640, img_h = r.height > 0 ? r.height : 480;
  const size_t n = views.size();
  // A panel per image: a calibration engineer reads each view's pattern (a tilt, a corner that
  // does not fit) where overlaid colours would hide it.
  const size_t cols = n <= 3 ? std::max<size_t>(n, 1)
                             : std::min<size_t>(6, static_cast<size_t>(std::ceil(std::sqrt(n))));
  const size_t rows = (n + cols - 1) / cols;
  const double panel_w = 300, k = panel_w / img_w, panel_h = img_h * k;
  const double gap = 16, label_h = 18, header_h = 64;
  const double radial_h = 300;
  const double width = std::max(gap + cols * (panel_w + gap), 2 * gap + 640);
  const double grid_h = rows * (label_h + panel_h + gap);
  const double height = header_h + grid_h + radial_h + 2 * gap;

  std::string s = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0:.0f}\" height=\"{1:.0f}\" "
      "viewBox=\"0 0 {0:.0f} {1:.0f}\" font-family=\"sans-serif\" font-size=\"11\">\n",
      width, height);
  s += "<title>omnimeter calibrate intrinsics: residuals and radial distortion</title>\n";
  s += "<defs><marker id=\"arrow\" viewBox=\"0 0 10 10\" refX=\"9\" refY=\"5\" markerWidth=\"5\" "
       "markerHeight=\"5\" orient=\"auto\"><path d=\"M0,0 L10,5 L0,10 z\" "
       "fill=\"#c0392b\"/></marker></defs>\n";
  s += fmt::format("<rect width=\"{:.0f}\" height=\"{:.0f}\" fill=\"#fff\"/>\n", width, height);
  size_t points = 0;
  for (const IntrinsicsView& v : views) points += v.points.size();
  s += fmt::format(
      "<text x=\"{}\" y=\"20\" font-size=\"14\" font-weight=\"bold\">reprojection residuals "
      "\u00d7{:g}: {} images, {} points, {:.0f}x{:.0f} px, rms {:.4f} px per point</text>\n",
      gap, scale, n, points, img_w, img_h, r.rms_px);
  // The key: one arrow of a round residual near the largest, drawn at the plot's scale.
  const double key_px = nice_floor(std::max(img_w / 25 / scale, 1e-9));
  s += fmt::format(
      "<text x=\"{}\" y=\"40\">each point at its detected position (bias-corrected centre for "
      "circles); arrow from it to the model's reprojection, {:g} times its length. Key:</text>\n",
      gap, scale);
  s += fmt::format(
      "<line x1=\"{0}\" y1=\"54\" x2=\"{1:.2f}\" y2=\"54\" stroke=\"#c0392b\" "
      "marker-end=\"url(#arrow)\"/><text x=\"{2:.2f}\" y=\"58\">{3:g} px residual</text>\n",
      gap, gap + key_px * scale * k, gap + key_px * scale * k + 6, key_px);

  for (size_t v = 0; v < n; ++v) {
    const double x0 = gap + (v % cols) * (panel_w + gap);
    const double y0 = header_h + (v / cols) * (label_h + panel_h + gap);
    const double rms = v < r.per_image_rms_px.size() ? r.per_image_rms_px[v] : 0;
    const std::vector<Eigen::Vector2d> e = residuals(views, r, v);
    double largest = 0;
    for (const Eigen::Vector2d& d : e) largest = std::max(largest, d.norm());
    s += fmt::format("<g class=\"image\" transform=\"translate({:.2f},{:.2f})\">\n", x0, y0);
    s += fmt::format(
        "<text class=\"image-label\" x=\"0\" y=\"12\"><title>{}</title>{}: rms {:.4f} px per "
        "point, max {:.3f} px</text>\n",
        xml_escape(views[v].name), xml_escape(base_name(views[v].name)), rms, largest);
    s += fmt::format(
        "<rect x=\"0\" y=\"{:.2f}\" width=\"{:.2f}\" height=\"{:.2f}\" fill=\"#f7f7f7\" "
        "stroke=\"#999\"/>\n",
        label_h, panel_w, panel_h);
    const auto X = [&](double u) { return u * k; };
    const auto Y = [&](double vv) { return label_h + vv * k; };
    s += fmt::format(
        "<path class=\"principal-point\" d=\"M{0:.2f},{1:.2f} h8 M{0:.2f},{1:.2f} h-8 "
        "M{0:.2f},{1:.2f} v8 M{0:.2f},{1:.2f} v-8\" stroke=\"#555\"/>\n",
        X(r.camera.u0), Y(r.camera.v0));
    const std::vector<Eigen::Vector2d>& px = fitted_pixels(views, r, v);
    for (size_t p = 0; p < e.size(); ++p) {
      const Eigen::Vector2d a = px[p], b = px[p] + scale * e[p];
      s += fmt::format(
          "<circle class=\"point\" cx=\"{:.2f}\" cy=\"{:.2f}\" r=\"1.4\" fill=\"#1f3b57\"/>"
          "<line class=\"residual\" x1=\"{:.2f}\" y1=\"{:.2f}\" x2=\"{:.2f}\" y2=\"{:.2f}\" "
          "stroke=\"#c0392b\" marker-end=\"url(#arrow)\"/>\n",
          X(a.x()), Y(a.y()), X(a.x()), Y(a.y()), X(b.x()), Y(b.y()));
    }
    s += "</g>\n";
  }
  s += fmt::format("<g class=\"radial\" transform=\"translate({:.2f},{:.2f})\">\n", gap,
                   header_h + grid_h + gap);
  s += radial_plot(views, r, width - 2 * gap);
  s += "</g>\n</svg>\n";
  return s;
}

void write_intrinsics_plot(const std::string& path, const std::vector<IntrinsicsView>& views,
                           const IntrinsicsResult& result, const IntrinsicsPlotOptions& options) {
  io::write_file_atomic(path, intrinsics_plot_svg(views, result, options));
}

}  // namespace omni::report
