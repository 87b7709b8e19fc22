// Circle grids: layout and detection (see circle_grid.hpp).
#include "core/vision/circle_grid.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <string>
#include <vector>

#include "core/common/error.hpp"
#include "core/vision/blob_detect.hpp"
#include "core/vision/centre_refine.hpp"

namespace omni::vision {

double CircleGrid::neighbour_distance_m() const {
  return layout == Layout::kSymmetric ? pitch_m : std::sqrt(2.0) * pitch_m;
}

Eigen::Vector3d CircleGrid::centre_in_board(int i, int j) const {
  if (layout == Layout::kSymmetric) return {j * pitch_m, i * pitch_m, 0.0};
  return {(2 * j + i % 2) * pitch_m, i * pitch_m, 0.0};
}

std::vector<Eigen::Vector3d> CircleGrid::centres_in_board() const {
  std::vector<Eigen::Vector3d> out;
  out.reserve(num_circles());
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < cols; ++j) out.push_back(centre_in_board(i, j));
  return out;
}

CircleGridCentres detect_circle_grid(const vpImage<unsigned char>& image, const CircleGrid& grid,
                                     const CircleGridOptions& options) {
  if (image.getWidth() == 0 || image.getHeight() == 0) {
    throw InvalidArgument("detect_circle_grid: empty image");
  }
  const cv::Mat m(static_cast<int>(image.getHeight()), static_cast<int>(image.getWidth()), CV_8UC1,
                  const_cast<unsigned char*>(image.bitmap));
  std::vector<cv::Point2f> found;
  const int flags = grid.layout == CircleGrid::Layout::kSymmetric ? cv::CALIB_CB_SYMMETRIC_GRID
                                                                  : cv::CALIB_CB_ASYMMETRIC_GRID;
  bool ok = false;
  try {
    // The default grid finder first; at oblique views it can fail where the clustering one
    // (more robust to perspective, more sensitive to clutter) succeeds.
    ok = cv::findCirclesGrid(m, cv::Size(grid.cols, grid.rows), found, flags) ||
         cv::findCirclesGrid(m, cv::Size(grid.cols, grid.rows), found,
                             flags | cv::CALIB_CB_CLUSTERING);
  } catch (const cv::Exception& e) {
    throw NotVisibleError(std::string("circle grid: cv::findCirclesGrid failed: ") + e.what());
  }
  const std::string what =
      std::to_string(grid.rows) + "x" + std::to_string(grid.cols) +
      (grid.layout == CircleGrid::Layout::kSymmetric ? " symmetric" : " asymmetric");
  if (!ok || found.size() != static_cast<size_t>(grid.num_circles())) {
    throw NotVisibleError("no " + what + " circle grid found (cv::findCirclesGrid)");
  }
  // Seeds for the refinement: the project's own blobs (their moments give the window's shape),
  // each matched to OpenCV's centre within a third of the local spacing.
  BlobOptions bo;
  bo.downsample = 1;
  const std::vector<Blob> blobs = detect_blobs(image, bo);
  auto where_of = [&](size_t k) {
    return "circle " + std::to_string(k / grid.cols) + "," + std::to_string(k % grid.cols) +
           " near (" + std::to_string(found[k].x) + ", " + std::to_string(found[k].y) + ") px";
  };
  CircleGridCentres out;
  RefineOptions refine;
  refine.measure_edge = true;
  if (options.edge_band_px > 0) refine.edge_band_px = options.edge_band_px;
  refine.check();
  // Each circle's seed first, so that every refinement can leave its neighbours' windows out
  // of its background ring.
  std::vector<DotSeed> seeds;
  seeds.reserve(found.size());
  for (size_t k = 0; k < found.size(); ++k) {
    const Eigen::Vector2d c(found[k].x, found[k].y);
    double spacing = std::numeric_limits<double>::infinity();
    for (size_t l = 0; l < found.size(); ++l) {
      if (l != k) spacing = std::min(spacing, (Eigen::Vector2d(found[l].x, found[l].y) - c).norm());
    }
    const Blob* best = nullptr;
    double best_d = spacing / 3;
    for (const Blob& b : blobs) {
      const double d = (b.centre_px - c).norm();
      if (d < best_d) {
        best_d = d;
        best = &b;
      }
    }
    if (!best) throw NotVisibleError(what + " grid: " + where_of(k) + ": no dark blob there");
    seeds.push_back({best->centre_px, best->cov_px2});
  }
  std::vector<RefinedDot> dots;
  dots.reserve(found.size());
  for (size_t k = 0; k < found.size(); ++k) {
    const RefinedDot rd = refine_dot(image, seeds[k].centre_px, seeds[k].cov_px2, refine, seeds);
    if (!rd.ok) throw NotVisibleError(what + " grid: " + where_of(k) + ": centre not refined");
    dots.push_back(rd);
  }
  // The image's blur, pooled over its dots (the median: a dot whose profile a neighbour's edge
  // reaches does not move it), and the band it needs. One band for the whole image, so that its
  // centres are alike; a dot whose window (or the image) cannot hold that band, which would cut
  // the edge's tails and bias its centre, takes the window's centroid instead (noisier, and
  // pulled slightly up the illumination gradient: docs/calibration.md "The band's width").
  std::vector<double> sigmas;
  for (const RefinedDot& rd : dots)
    if (std::isfinite(rd.edge_sigma_px)) sigmas.push_back(rd.edge_sigma_px);
  if (2 * sigmas.size() > dots.size()) {
    const size_t mid = sigmas.size() / 2;
    std::nth_element(sigmas.begin(), sigmas.begin() + mid, sigmas.end());
    out.edge_sigma_px = sigmas[mid];
    out.edge_blur_px = blur_of_edge_sigma(out.edge_sigma_px);
    out.edge_band_px = edge_band_for_blur(out.edge_sigma_px);
  }
  // A given band (or the window): the first pass's centres.
  if (options.edge_band_px >= 0) out.edge_band_px = options.edge_band_px;
  for (size_t k = 0; k < dots.size(); ++k) {
    Eigen::Vector2d centre = dots[k].centre_px;
    if (options.edge_band_px < 0) {
      if (out.edge_band_px > 0 && out.edge_band_px <= edge_band_reach_px(image, dots[k], refine)) {
        centre = edge_band_centre(image, dots[k], out.edge_band_px, out.edge_sigma_px);
      } else {
        centre = dots[k].window_centre_px;
        ++out.window_centroid_dots;
      }
    }
    const Eigen::Vector2d c(found[k].x, found[k].y);
    out.max_refine_shift_px = std::max(out.max_refine_shift_px, (centre - c).norm());
    out.centres_px.push_back(centre);
  }
  return out;
}

std::string CircleGridCentres::centre_method() const {
  if (!std::isfinite(edge_sigma_px)) return "edge not measured: window centroid";
  char buf[160];
  // Below the pixel's own 0.29 px the edge has overshoot (a sharpened image).
  const int n =
      edge_sigma_px * edge_sigma_px < 1.0 / 12
          ? std::snprintf(buf, sizeof buf,
                          "edge sigma %.2f px (sharper than the pixel): ", edge_sigma_px)
          : std::snprintf(buf, sizeof buf, "edge sigma %.2f px (blur %.2f px): ", edge_sigma_px,
                          edge_blur_px);
  if (window_centroid_dots == 0) {
    std::snprintf(buf + n, sizeof buf - n, "edge band %.2f px", edge_band_px);
  } else if (window_centroid_dots < centres_px.size()) {
    std::snprintf(buf + n, sizeof buf - n,
                  "edge band %.2f px, window centroid on %zu dots whose window cannot hold it",
                  edge_band_px, window_centroid_dots);
  } else {
    std::snprintf(buf + n, sizeof buf - n, "window centroid (the edge band would need %.2f px)",
                  edge_band_px);
  }
  return buf;
}

}  // namespace omni::vision
