// Circle grids: layout and detection (see circle_grid.hpp).
#include "core/vision/circle_grid.hpp"

#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <string>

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

CircleGridCentres detect_circle_grid(const vpImage<unsigned char>& image, const CircleGrid& grid) {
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
  CircleGridCentres out;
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
    const std::string where = "circle " + std::to_string(k / grid.cols) + "," +
                              std::to_string(k % grid.cols) + " near (" + std::to_string(c.x()) +
                              ", " + std::to_string(c.y()) + ") px";
    if (!best) throw NotVisibleError(what + " grid: " + where + ": no dark blob there");
    RefineOptions refine;
    refine.edge_band_px = kCircleGridEdgeBandPx;
    const RefinedDot rd = refine_dot(image, best->centre_px, best->cov_px2, refine);
    if (!rd.ok) throw NotVisibleError(what + " grid: " + where + ": centre not refined");
    out.max_refine_shift_px = std::max(out.max_refine_shift_px, (rd.centre_px - c).norm());
    out.centres_px.push_back(rd.centre_px);
  }
  return out;
}

}  // namespace omni::vision
