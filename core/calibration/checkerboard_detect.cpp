#include "core/calibration/checkerboard_detect.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "core/common/error.hpp"

namespace omni {
namespace {

// Mean grey level of the image around the board-frame point (x, y) [squares], via the homography
// from the inner corners.
double grey_at(const cv::Mat& img, const cv::Mat& h, double x, double y) {
  std::vector<cv::Point2d> in{{x, y}}, out;
  cv::perspectiveTransform(in, out, h);
  const int u = static_cast<int>(std::lround(out[0].x));
  const int v = static_cast<int>(std::lround(out[0].y));
  double sum = 0;
  int n = 0;
  for (int dv = -2; dv <= 2; ++dv)
    for (int du = -2; du <= 2; ++du) {
      const int uu = u + du, vv = v + dv;
      if (uu < 0 || vv < 0 || uu >= img.cols || vv >= img.rows) continue;
      sum += img.at<unsigned char>(vv, uu);
      ++n;
    }
  return n ? sum / n : 128.0;
}

}  // namespace

std::vector<Eigen::Vector2d> detect_checkerboard(const unsigned char* pixels, unsigned width,
                                                 unsigned height, const Checkerboard& board) {
  if (!pixels || width == 0 || height == 0) {
    throw InvalidArgument("detect_checkerboard: empty image");
  }
  const cv::Mat img(static_cast<int>(height), static_cast<int>(width), CV_8UC1,
                    const_cast<unsigned char*>(pixels));
  const cv::Size pattern(board.inner_cols, board.inner_rows);
  std::vector<cv::Point2f> corners;
  // Large images: search on a half-size copy, refine at full resolution.
  const double scale = width > 1600 ? 0.5 : 1.0;
  cv::Mat small;
  if (scale < 1.0) {
    cv::resize(img, small, cv::Size(), scale, scale, cv::INTER_AREA);
  } else {
    small = img;
  }
  const bool found = cv::findChessboardCorners(
      small, pattern, corners, cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE);
  if (!found || static_cast<int>(corners.size()) != board.num_corners()) {
    throw NotVisibleError("checkerboard " + std::to_string(board.inner_cols) + "x" +
                          std::to_string(board.inner_rows) + " not found whole in the image");
  }
  for (auto& c : corners) c *= static_cast<float>(1.0 / scale);
  cv::cornerSubPix(img, corners, cv::Size(7, 7), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-3));
  // Orientation: try the candidate orderings, keep the one with a dark square beyond (0, 0).
  const int cols = board.inner_cols, rows = board.inner_rows;
  auto reorder = [&](int variant) {
    std::vector<cv::Point2f> out(corners.size());
    for (int i = 0; i < rows; ++i)
      for (int j = 0; j < cols; ++j) {
        int src = i * cols + j;
        if (variant == 1) src = (rows - 1 - i) * cols + (cols - 1 - j);
        out[i * cols + j] = corners[src];
      }
    return out;
  };
  std::vector<cv::Point2f> best;
  double best_dark = 1e9;
  for (int variant = 0; variant < 2; ++variant) {
    const std::vector<cv::Point2f> c = reorder(variant);
    std::vector<cv::Point2f> grid;
    for (int i = 0; i < rows; ++i)
      for (int j = 0; j < cols; ++j)
        grid.emplace_back(static_cast<float>(j), static_cast<float>(i));
    const cv::Mat h = cv::findHomography(grid, c);
    if (h.empty()) continue;
    // the square beyond corner (0, 0) minus its neighbour beyond (0, 1): negative when dark
    const double contrast = grey_at(img, h, -0.5, -0.5) - grey_at(img, h, 0.5, -0.5);
    if (contrast < best_dark) {
      best_dark = contrast;
      best = c;
    }
  }
  if (best.empty()) throw NotVisibleError("checkerboard: corner ordering failed");
  std::vector<Eigen::Vector2d> out;
  out.reserve(best.size());
  for (const auto& p : best) out.emplace_back(p.x, p.y);
  return out;
}

}  // namespace omni
