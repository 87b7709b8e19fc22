// Checkerboard corners and pose (see checkerboard_detect.hpp).
#include "core/vision/checkerboard_detect.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "core/common/error.hpp"
#include "core/vision/pose.hpp"

namespace omni::vision {
namespace {

cv::Mat as_mat(const vpImage<unsigned char>& image) {
  return cv::Mat(static_cast<int>(image.getHeight()), static_cast<int>(image.getWidth()), CV_8UC1,
                 const_cast<unsigned char*>(image.bitmap));
}

// Homography board (j, i) → image and its rms residual [px].
bool fit_homography(const Checkerboard& b, const std::vector<cv::Point2f>& c, cv::Mat& h,
                    double& rms) {
  std::vector<cv::Point2f> grid;
  for (int i = 0; i < b.inner_rows; ++i)
    for (int j = 0; j < b.inner_cols; ++j)
      grid.emplace_back(static_cast<float>(j), static_cast<float>(i));
  h = cv::findHomography(grid, c, 0);
  if (h.empty()) return false;
  std::vector<cv::Point2f> pred;
  cv::perspectiveTransform(grid, pred, h);
  double s = 0;
  for (size_t k = 0; k < c.size(); ++k) {
    const double dx = pred[k].x - c[k].x, dy = pred[k].y - c[k].y;
    s += dx * dx + dy * dy;
  }
  rms = std::sqrt(s / c.size());
  return true;
}

// Mean square size in pixels (corner spacing).
double square_px(const Checkerboard& b, const std::vector<cv::Point2f>& c) {
  double s = 0;
  int n = 0;
  for (int i = 0; i < b.inner_rows; ++i)
    for (int j = 0; j + 1 < b.inner_cols; ++j) {
      const auto& p = c[i * b.inner_cols + j];
      const auto& q = c[i * b.inner_cols + j + 1];
      s += std::hypot(p.x - q.x, p.y - q.y);
      ++n;
    }
  return n ? s / n : 0.0;
}

// cornerSubPix's condition (the image gradient at every point of the window is orthogonal to the
// vector from the corner to that point, in least squares) solved on the pixel grid itself:
// cornerSubPix samples its window bilinearly at the estimate's sub-pixel position, and on a
// sharp image that resampling and the undersampled edges pull the corner towards pixel edges
// (docs/vision.md "Checkerboard"). Here the gradients are central differences of a patch smoothed
// by a Gaussian of σ `smooth_px` (enough that an edge spans several pixels), taken at the pixels
// themselves, weighted by a biweight of radius `radius_px` that falls smoothly to zero around the
// estimate. Iterated from cornerSubPix's corner; a corner whose system is singular is kept.
void refine_on_grid(const cv::Mat& img, double smooth_px, double radius_px, cv::Point2f& corner) {
  const int reach = static_cast<int>(std::ceil(3 * smooth_px));
  const int r = static_cast<int>(std::ceil(radius_px));
  constexpr int kSlack = 4;  // the estimate may move this far before the patch is smoothed again
  double qx = corner.x, qy = corner.y;
  cv::Mat smooth;
  cv::Rect roi;
  int patch_x = 0, patch_y = 0;
  for (int it = 0; it < 20; ++it) {
    const int cx = static_cast<int>(std::lround(qx)), cy = static_cast<int>(std::lround(qy));
    if (smooth.empty() || std::abs(cx - patch_x) > kSlack || std::abs(cy - patch_y) > kSlack) {
      patch_x = cx;
      patch_y = cy;
      const int h = r + 1 + kSlack + reach;
      roi = cv::Rect(cx - h, cy - h, 2 * h + 1, 2 * h + 1) & cv::Rect(0, 0, img.cols, img.rows);
      if (roi.width < 3 || roi.height < 3) return;
      cv::Mat f;
      img(roi).convertTo(f, CV_32F);
      cv::GaussianBlur(f, smooth, cv::Size(0, 0), smooth_px, smooth_px, cv::BORDER_REPLICATE);
    }
    double a = 0, b = 0, c = 0, bx = 0, by = 0;
    for (int y = cy - r; y <= cy + r; ++y) {
      const int v = y - roi.y;
      if (v < 1 || v >= smooth.rows - 1) continue;
      const float* row = smooth.ptr<float>(v);
      const float* up = smooth.ptr<float>(v - 1);
      const float* down = smooth.ptr<float>(v + 1);
      const double dy = y - qy;
      for (int x = cx - r; x <= cx + r; ++x) {
        const int u = x - roi.x;
        if (u < 1 || u >= smooth.cols - 1) continue;
        const double dx = x - qx;
        const double t = (dx * dx + dy * dy) / (radius_px * radius_px);
        if (t >= 1) continue;
        const double w = (1 - t) * (1 - t);
        const double gx = 0.5 * (row[u + 1] - row[u - 1]), gy = 0.5 * (down[u] - up[u]);
        const double gxx = w * gx * gx, gxy = w * gx * gy, gyy = w * gy * gy;
        a += gxx;
        b += gxy;
        c += gyy;
        bx += gxx * x + gxy * y;
        by += gxy * x + gyy * y;
      }
    }
    const double det = a * c - b * b;
    if (!(det > 1e-12 * (a + c) * (a + c))) return;  // flat or one edge only: keep the corner
    const double nx = (c * bx - b * by) / det, ny = (a * by - b * bx) / det;
    const double step = std::hypot(nx - qx, ny - qy);
    qx = nx;
    qy = ny;
    if (step < 1e-4) break;
  }
  corner = cv::Point2f(static_cast<float>(qx), static_cast<float>(qy));
}

void subpix(const cv::Mat& img, const Checkerboard& b, CornerRefinement how,
            std::vector<cv::Point2f>& c) {
  const double sq = square_px(b, c);
  const int win = std::clamp(static_cast<int>(0.3 * sq), 2, 11);
  cv::cornerSubPix(img, c, cv::Size(win, win), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 40, 0.001));
  if (how == CornerRefinement::kOpenCV) return;
  // σ 1.5 px makes every edge at least ~1.5 px wide whatever the camera's blur; on small squares
  // it is cut so that the smoothing and the window (1.5 × cornerSubPix's half-width, ≤ 0.45
  // square) stay clear of the next corner.
  const double smooth_px = std::min(1.5, 0.1 * sq);
  const double radius_px = 1.5 * win;
  for (auto& p : c) {
    const cv::Point2f start = p;
    refine_on_grid(img, smooth_px, radius_px, p);
    // A corner that ran off (it should move by hundredths of a pixel) keeps cornerSubPix's.
    if (!(std::hypot(p.x - start.x, p.y - start.y) < 0.5)) p = start;
  }
}

// Cold search on a downsampled copy, refined at full resolution. Empty if not found.
std::vector<cv::Point2f> cold(const cv::Mat& img, const Checkerboard& b, int max_width,
                              CornerRefinement how) {
  int f = 1;
  while (img.cols / f > max_width && f < 8) f *= 2;
  const cv::Size pattern(b.inner_cols, b.inner_rows);
  const int flags = cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE;
  std::vector<cv::Point2f> c;
  for (; f >= 1; f /= 2) {
    cv::Mat small = img;
    if (f > 1) cv::resize(img, small, cv::Size(img.cols / f, img.rows / f), 0, 0, cv::INTER_AREA);
    c.clear();
    // FAST_CHECK alone: without it OpenCV spends seconds on an image without a board.
    if (cv::findChessboardCorners(small, pattern, c, flags | cv::CALIB_CB_FAST_CHECK)) {
      // Pixel centre convention: search pixel x covers full-res [f·x, f·x + f).
      for (auto& p : c) p = {(p.x + 0.5f) * f - 0.5f, (p.y + 0.5f) * f - 0.5f};
      subpix(img, b, how, c);
      return c;
    }
  }
  return {};
}

}  // namespace

void CheckerboardOptions::check() const {
  if (max_search_width_px < 16)
    throw InvalidArgument("CheckerboardOptions.max_search_width_px must be >= 16, got " +
                          std::to_string(max_search_width_px));
  if (!(max_homography_rms_px > 0))
    throw InvalidArgument("CheckerboardOptions.max_homography_rms_px must be > 0");
}

BoardCorners detect_checkerboard_corners(const vpImage<unsigned char>& image, const Checkerboard& b,
                                         const CheckerboardOptions& opt,
                                         const std::vector<Eigen::Vector2d>* previous) {
  opt.check();
  if (image.getWidth() == 0 || image.getHeight() == 0)
    throw InvalidArgument("detect_checkerboard: empty image");
  if (b.inner_cols < 2 || b.inner_rows < 2 || (b.inner_cols + b.inner_rows) % 2 == 0)
    throw InvalidArgument("detect_checkerboard: inner_cols + inner_rows must be odd (got " +
                          std::to_string(b.inner_cols) + " + " + std::to_string(b.inner_rows) +
                          "): otherwise a 180-degree turn of the board is ambiguous");
  const cv::Mat img = as_mat(image);
  BoardCorners out;
  std::vector<cv::Point2f> c;
  if (previous && static_cast<int>(previous->size()) == b.num_corners()) {
    for (const auto& p : *previous)
      c.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
    const std::vector<cv::Point2f> start = c;
    const double sq = square_px(b, c);
    // Coarse pass on a 4× smaller copy (its window reaches ~4× farther), then full resolution.
    // Only the region around the previous corners (plus a square) is resized.
    const int f = sq >= 40 ? 4 : 1;
    if (f > 1) {
      const cv::Rect bbox = cv::boundingRect(c);
      const int pad = static_cast<int>(sq) + 8 * f;
      cv::Rect roi(bbox.x - pad, bbox.y - pad, bbox.width + 2 * pad, bbox.height + 2 * pad);
      roi &= cv::Rect(0, 0, img.cols, img.rows);
      roi.x -= roi.x % f;
      roi.y -= roi.y % f;
      roi.width -= roi.width % f;
      roi.height -= roi.height % f;
      if (roi.width >= 8 * f && roi.height >= 8 * f) {
        cv::Mat small;
        cv::resize(img(roi), small, cv::Size(roi.width / f, roi.height / f), 0, 0, cv::INTER_AREA);
        for (auto& p : c) p = {(p.x - roi.x + 0.5f) / f - 0.5f, (p.y - roi.y + 0.5f) / f - 0.5f};
        const int win = std::clamp(static_cast<int>(0.3 * sq / f), 2, 11);
        cv::cornerSubPix(
            small, c, cv::Size(win, win), cv::Size(-1, -1),
            cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 20, 0.01));
        for (auto& p : c) p = {(p.x + 0.5f) * f - 0.5f + roi.x, (p.y + 0.5f) * f - 0.5f + roi.y};
      }
    }
    subpix(img, b, opt.refinement, c);
    cv::Mat h;
    double rms = 1e9;
    bool ok = fit_homography(b, c, h, rms) && rms <= opt.max_homography_rms_px;
    for (size_t k = 0; k < c.size() && ok; ++k)
      ok = std::hypot(c[k].x - start[k].x, c[k].y - start[k].y) < sq / 3;
    if (ok) {
      out.fast_path = true;
    } else {
      c.clear();
    }
  }
  if (c.empty()) {
    c = cold(img, b, opt.max_search_width_px, opt.refinement);
    if (c.empty()) throw NotVisibleError("checkerboard not found");
    // 180° ambiguity: the square outside corner 0 (board (−½, −½) squares) must be black.
    cv::Mat h;
    double rms = 0;
    if (!fit_homography(b, c, h, rms)) throw NotVisibleError("checkerboard corners degenerate");
    auto grey_at = [&](double j, double i) {
      std::vector<cv::Point2f> in{{static_cast<float>(j), static_cast<float>(i)}}, o;
      cv::perspectiveTransform(in, o, h);
      const int x = std::clamp(static_cast<int>(std::lround(o[0].x)), 0, img.cols - 1);
      const int y = std::clamp(static_cast<int>(std::lround(o[0].y)), 0, img.rows - 1);
      return static_cast<int>(img.at<unsigned char>(y, x));
    };
    const int first = grey_at(-0.5, -0.5);
    const int last = grey_at(b.inner_cols - 0.5, b.inner_rows - 0.5);
    if (first > last) std::reverse(c.begin(), c.end());
  }
  for (const auto& p : c) out.corners_px.emplace_back(p.x, p.y);
  // Handedness: the board's x (along j) and y (along i) are right-handed in a front view. The
  // colour pattern is symmetric under one reflection (j ↦ inner_cols−1−j if inner_cols is odd,
  // i ↦ inner_rows−1−i otherwise), so OpenCV may list a reflected order; undo it.
  const Eigen::Vector2d ex = out.corners_px[b.inner_cols - 1] - out.corners_px[0];
  const Eigen::Vector2d ey = out.corners_px[(b.inner_rows - 1) * b.inner_cols] - out.corners_px[0];
  if (ex.x() * ey.y() - ex.y() * ey.x() < 0) {
    std::vector<Eigen::Vector2d> fixed(out.corners_px.size());
    for (int i = 0; i < b.inner_rows; ++i)
      for (int j = 0; j < b.inner_cols; ++j) {
        const int si = b.inner_cols % 2 ? i : b.inner_rows - 1 - i;
        const int sj = b.inner_cols % 2 ? b.inner_cols - 1 - j : j;
        fixed[i * b.inner_cols + j] = out.corners_px[si * b.inner_cols + sj];
      }
    out.corners_px = fixed;
  }
  return out;
}

BoardObservation detect_checkerboard(const vpImage<unsigned char>& image,
                                     const camera::Intrinsicsd& cam, const Checkerboard& b,
                                     const CheckerboardOptions& opt,
                                     const std::vector<Eigen::Vector2d>* previous) {
  BoardCorners corners = detect_checkerboard_corners(image, b, opt, previous);
  const PoseEstimate pose = estimate_pose(cam, b.corners_in_board(), corners.corners_px,
                                          std::nullopt, opt.refine_pose ? 30 : 0);
  BoardObservation out;
  out.corners_px = std::move(corners.corners_px);
  out.fast_path = corners.fast_path;
  out.cam_from_board = pose.cam_from_object;
  out.pose_covariance = pose.covariance;
  out.reprojection_rms_px = pose.rms_px;
  return out;
}

}  // namespace omni::vision
