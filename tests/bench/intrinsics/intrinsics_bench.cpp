// bench_intrinsics: circle-grid intrinsics three ways against the truth (docs/calibration.md
// "Intrinsics: circle grids against OpenCV and ViSP").
//
// Each draw: a camera of known px, py, u0, v0, kud (kdu = 0) drawn at random; 10 views of a 7×9
// grid of 12 mm circles at 20 mm pitch rendered at 640×480 by core/sim (blur, noise, illumination
// gradient as sim::ImageFormation's defaults), each tilted by max·[0.5, 1] about a random axis in
// the board plane, placed at random in the image with every circle inside it. The same images are
// then calibrated three ways:
//   ours    vision::detect_circle_grid's centroids, calibrate_intrinsics (perspective bias of the
//           centres corrected with the current model, iterated);
//   opencv  cv::findCirclesGrid's centres (blob centres, what OpenCV's users have), then
//           cv::calibrateCamera with k1 only (CALIB_FIX_K2 | CALIB_FIX_K3 |
//           CALIB_ZERO_TANGENT_DIST);
//   visp    vpCalibration::computeCalibrationMulti(CALIB_VIRTUAL_VS_DIST) on OpenCV's centres.
// Views where either detector fails are left out of all three (views_used_*, views_failed_*).
// Every centre is labelled by the nearest true image of a circle centre, so that all three see the
// same board points whatever order the detector returned.
//
// Distortion: OpenCV's k1 with k2 = k3 = p1 = p2 = 0 is x_d = x·(1 + k1·r²) with r² = x² + y² of
// the undistorted normalised coordinates, exactly ViSP's kud (perspectiveProjWithDistortion's
// metre→pixel map, u = u0 + px·x·(1 + kud·r²)): k1 is compared with the true kud directly.
//
// Errors per draw: focal √((Δpx² + Δpy²)/2), principal point √((Δu0² + Δv0²)/2), |Δkud|; per level
// and overall, the RMS of these over the draws. Keys: *_focal_err_px, *_pp_err_px, *_kud_err for
// ours, opencv, visp; ratio_focal_err_vs_opencv and ratio_pp_err_vs_opencv (ours / OpenCV's);
// the same per level with the suffix _20deg, _40deg, _60deg (the level's largest tilt).
// Centres against the true images of the circle centres (what explains the errors):
// ours_raw_centre_rms_px (our centroids), ours_centre_rms_px / _max_px (after the bias
// correction, the centres of the last fit), opencv_centre_rms_px / _max_px (findCirclesGrid's);
// ours_centre_fisher_ratio, opencv_centre_fisher_ratio: the mean of eᵀFe/2 over the centres (e
// the error, F the centre's Fisher information, centre_information): 1 for unbiased centres at
// their Cramér–Rao bound, more for noisier or biased ones.
// ours_raw_{focal,pp}_err_px: calibrate_intrinsics on our centroids without the bias correction;
// exact_centres_{focal,pp}_err_px: on the exact images of the circle centres (the estimator and
// model alone, without any centre error: ≈ 1e-12 px, so every error above is the centres').
// Speed: *_calibration_s, the mean wall time per set of 10 VGA images of the calibration alone
// (from the centres), *_detect_s of the centres' detection, measured side by side on the same
// images (ratio_calibration_s_vs_opencv, ratio_total_s_vs_opencv).
// Uncertainty (docs/calibration.md "Uncertainty of the intrinsics"): per draw, whether each of
// ours' five parameters is within ±1.96σ of the truth (σ from IntrinsicsResult::covariance) and
// the NEES eᵀC⁻¹e: ours_param_coverage95 (pooled over the parameters and draws, nominal 0.95),
// ours_coverage95_{px,py,u0,v0,kud}, ours_nees5_mean (expect 5), ours_coverage_samples (5 per
// draw), ours_coverage_draws, per level too; the same on rendered checkerboards (9×6 inner
// corners, 20 mm squares, tilts 10–40°, detect_checkerboard_corners) with the prefix
// ours_checkerboard_.
// 5 MP speed: 10 views rendered at 2592×1944 of the circle grid (keys *_5mp) and of the
// checkerboard (*_5mp_checkerboard), detected and calibrated ours and OpenCV's way (OpenCV's
// checkerboard: findChessboardCorners at full resolution and cornerSubPix): ours_detect_s_5mp,
// opencv_detect_s_5mp, ours_calibration_s_5mp, opencv_calibration_s_5mp per set of 10 images,
// ratio_{detect,calibration,total}_s_vs_opencv_5mp.
// --quick: 2 draws per level (6 circle sets, 6 checkerboard sets) and the two 5 MP sets.
// --blur-px X: the VGA circle grids rendered with X px of blur instead of the renderer's default
// (key render_blur_px, only then); --views N: N views per VGA circle-grid draw instead of 10
// (views_per_draw). The checkerboards and the 5 MP sets keep their defaults.
// The Cramér–Rao bound (crb_*): for each draw the covariance of the best unbiased calibration from
// these images' circle centres (crb_intrinsics: each centre's Fisher information from the view
// rendered without noise, shifted by ±0.1 px, propagated through the projection at the truth),
// reported as the expected errors in the same RMS form: crb_focal_err_px, crb_pp_err_px,
// crb_kud_err, per level too, and ratio_crb_{focal,pp}_err_vs_opencv: the least ratio to OpenCV's
// any centre estimator could reach on these images. ours_stated_{focal,pp}_err_px: the same form of
// ours' own covariance (what it says its errors are). It measures; it never asserts.
#include <visp3/vision/vpCalibration.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <functional>
#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>
#include <vector>

#include "core/calibration/intrinsics.hpp"
#include "core/sim/render.hpp"
#include "core/vision/checkerboard_detect.hpp"
#include "core/vision/circle_grid.hpp"
#include "core/vision/visp_camera.hpp"
#include "tests/bench/bench_main.hpp"
#include "tests/bench/intrinsics/cramer_rao.hpp"
#include "tests/core/calibration/testkit/rendered_boards.hpp"

using namespace omni;

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

constexpr unsigned kWidth = 640, kHeight = 480;

// "ours" is `calibrate intrinsics`'s pipeline: OpenCV's corner refinement (cornerSubPix).
vision::CheckerboardOptions opencv_corners() {
  vision::CheckerboardOptions o;
  o.refinement = vision::CornerRefinement::kOpenCV;
  return o;
}

// The image's pixels as an OpenCV matrix (no copy).
cv::Mat as_mat(const vpImage<unsigned char>& image) {
  return cv::Mat(static_cast<int>(image.getHeight()), static_cast<int>(image.getWidth()), CV_8UC1,
                 const_cast<unsigned char*>(image.bitmap));
}
constexpr int kViews = 10;

// The five compared parameters of one calibration.
struct Estimate {
  double px = 0, py = 0, u0 = 0, v0 = 0, kud = 0;
  bool ok = false;
};

struct Errors {
  double focal = 0, pp = 0, kud = 0;
};

Errors errors(const Estimate& e, const camera::Intrinsicsd& t) {
  Errors r;
  r.focal = std::sqrt(0.5 * ((e.px - t.px) * (e.px - t.px) + (e.py - t.py) * (e.py - t.py)));
  r.pp = std::sqrt(0.5 * ((e.u0 - t.u0) * (e.u0 - t.u0) + (e.v0 - t.v0) * (e.v0 - t.v0)));
  r.kud = std::abs(e.kud - t.kud);
  return r;
}

// Sums of squares over draws, for the RMS.
struct Accum {
  double focal_sq = 0, pp_sq = 0, kud_sq = 0;
  int n = 0, failed = 0;
  void add(const Errors& e) {
    focal_sq += e.focal * e.focal;
    pp_sq += e.pp * e.pp;
    kud_sq += e.kud * e.kud;
    ++n;
  }
  double focal() const { return n ? std::sqrt(focal_sq / n) : NAN; }
  double pp() const { return n ? std::sqrt(pp_sq / n) : NAN; }
  double kud() const { return n ? std::sqrt(kud_sq / n) : NAN; }
};

// Centre errors against the true images of the circle centres: RMS and largest [px].
// With the centre's Fisher information F (centre_information) also eᵀFe/2, whose mean is 1 for
// an unbiased centre at its Cramér–Rao bound (the error's χ² with 2 degrees of freedom, halved).
struct CentreErr {
  double sq = 0, max = 0, fisher = 0;
  long n = 0;
  void add(const Eigen::Vector2d& e, const Eigen::Matrix2d& information) {
    sq += e.squaredNorm();
    max = std::max(max, e.norm());
    fisher += 0.5 * e.dot(information * e);
    ++n;
  }
  void merge(const CentreErr& o) {
    sq += o.sq;
    max = std::max(max, o.max);
    fisher += o.fisher;
    n += o.n;
  }
  double rms() const { return n ? std::sqrt(sq / n) : NAN; }
  double fisher_ratio() const { return n ? fisher / n : NAN; }
};

// Monte Carlo check of calibrate_intrinsics' covariance: per draw the error e of (px, py, u0, v0,
// kud) against the truth, whether each |e_i| is within 1.96·σ_i (the nominal 95 %), and the NEES
// eᵀC⁻¹e (χ² with 5 degrees of freedom if C is right: mean 5).
struct Coverage {
  static constexpr const char* kNames[5] = {"px", "py", "u0", "v0", "kud"};
  int hits[5] = {0, 0, 0, 0, 0};
  int draws = 0;
  double nees_sum = 0;
  void add(const Estimate& e, const camera::Intrinsicsd& t, const Eigen::Matrix<double, 5, 5>& c) {
    const Eigen::Matrix<double, 5, 1> err(e.px - t.px, e.py - t.py, e.u0 - t.u0, e.v0 - t.v0,
                                          e.kud - t.kud);
    for (int i = 0; i < 5; ++i) hits[i] += std::abs(err[i]) <= 1.96 * std::sqrt(c(i, i));
    nees_sum += err.dot(c.ldlt().solve(err));
    ++draws;
  }
  void merge(const Coverage& o) {
    for (int i = 0; i < 5; ++i) hits[i] += o.hits[i];
    draws += o.draws;
    nees_sum += o.nees_sum;
  }
  double pooled() const {
    int h = 0;
    for (int i : hits) h += i;
    return draws ? static_cast<double>(h) / (5.0 * draws) : NAN;
  }
  // Keys `<prefix>param_coverage95`, `<prefix>coverage95_<parameter>`, `<prefix>nees5_mean`,
  // `<prefix>coverage_samples` (5 per draw), `<prefix>coverage_draws`.
  void put(nlohmann::json& j, const std::string& prefix, const std::string& suffix) const {
    j[prefix + "param_coverage95" + suffix] = pooled();
    for (int i = 0; i < 5; ++i) {
      j[prefix + "coverage95_" + kNames[i] + suffix] =
          draws ? static_cast<double>(hits[i]) / draws : NAN;
    }
    j[prefix + "nees5_mean" + suffix] = draws ? nees_sum / draws : NAN;
    j[prefix + "coverage_samples" + suffix] = 5 * draws;
    j[prefix + "coverage_draws" + suffix] = draws;
  }
};

struct Level {
  Coverage ours_coverage;
  Accum ours, opencv, visp, ours_raw, exact;
  Accum crb;         // the Cramér–Rao bound's expected errors (crb_intrinsics), not an estimate
  Accum ours_sigma;  // the expected errors ours states (its covariance), in the same form
  CentreErr ours_raw_centres, ours_centres, opencv_centres;
  int views_used = 0, views_failed = 0, draws = 0;
  double ours_calib_s = 0, opencv_calib_s = 0, visp_calib_s = 0, ours_detect_s = 0,
         opencv_detect_s = 0;
  int timed_sets = 0;
};

// Centres labelled by the nearest true image of a circle centre: the board points they belong to.
void label(const std::vector<Eigen::Vector2d>& found, const std::vector<vpImagePoint>& truth,
           const DotTarget& target, std::vector<Eigen::Vector3d>& points,
           std::vector<Eigen::Vector2d>& pixels, std::vector<Eigen::Vector2d>& true_px) {
  std::vector<Eigen::Vector2d> truth_px;
  for (const vpImagePoint& t : truth) truth_px.emplace_back(t.get_u(), t.get_v());
  points.clear();
  pixels.clear();
  true_px.clear();
  const std::vector<size_t> best = testkit::nearest_labels(found, truth_px);
  for (size_t k = 0; k < found.size(); ++k) {
    points.push_back(target.dot_in_target(static_cast<int>(best[k]) / target.cols,
                                          static_cast<int>(best[k]) % target.cols));
    pixels.push_back(found[k]);
    true_px.push_back(truth_px[best[k]]);
  }
}

void put(nlohmann::json& j, const std::string& suffix, const Level& l) {
  j["ours_focal_err_px" + suffix] = l.ours.focal();
  j["opencv_focal_err_px" + suffix] = l.opencv.focal();
  j["visp_focal_err_px" + suffix] = l.visp.focal();
  j["ours_pp_err_px" + suffix] = l.ours.pp();
  j["opencv_pp_err_px" + suffix] = l.opencv.pp();
  j["visp_pp_err_px" + suffix] = l.visp.pp();
  j["ours_kud_err" + suffix] = l.ours.kud();
  j["opencv_kud_err" + suffix] = l.opencv.kud();
  j["visp_kud_err" + suffix] = l.visp.kud();
  j["ratio_focal_err_vs_opencv" + suffix] = l.ours.focal() / l.opencv.focal();
  j["ratio_pp_err_vs_opencv" + suffix] = l.ours.pp() / l.opencv.pp();
  j["crb_focal_err_px" + suffix] = l.crb.focal();
  j["crb_pp_err_px" + suffix] = l.crb.pp();
  j["crb_kud_err" + suffix] = l.crb.kud();
  j["ratio_crb_focal_err_vs_opencv" + suffix] = l.crb.focal() / l.opencv.focal();
  j["ratio_crb_pp_err_vs_opencv" + suffix] = l.crb.pp() / l.opencv.pp();
  j["ours_stated_focal_err_px" + suffix] = l.ours_sigma.focal();
  j["ours_stated_pp_err_px" + suffix] = l.ours_sigma.pp();
  j["ours_raw_focal_err_px" + suffix] = l.ours_raw.focal();
  j["ours_raw_pp_err_px" + suffix] = l.ours_raw.pp();
  j["exact_centres_focal_err_px" + suffix] = l.exact.focal();
  j["exact_centres_pp_err_px" + suffix] = l.exact.pp();
  j["ours_centre_rms_px" + suffix] = l.ours_centres.rms();
  j["ours_centre_max_px" + suffix] = l.ours_centres.max;
  j["ours_raw_centre_rms_px" + suffix] = l.ours_raw_centres.rms();
  j["opencv_centre_rms_px" + suffix] = l.opencv_centres.rms();
  j["opencv_centre_max_px" + suffix] = l.opencv_centres.max;
  j["ours_centre_fisher_ratio" + suffix] = l.ours_centres.fisher_ratio();
  j["opencv_centre_fisher_ratio" + suffix] = l.opencv_centres.fisher_ratio();
  l.ours_coverage.put(j, "ours_", suffix);
  j["draws" + suffix] = l.draws;
  j["ours_failed" + suffix] = l.ours.failed;
  j["opencv_failed" + suffix] = l.opencv.failed;
  j["visp_failed" + suffix] = l.visp.failed;
  j["views_used" + suffix] = l.views_used;
  j["views_failed" + suffix] = l.views_failed;
}

void merge(Accum& into, const Accum& a) {
  into.focal_sq += a.focal_sq;
  into.pp_sq += a.pp_sq;
  into.kud_sq += a.kud_sq;
  into.n += a.n;
  into.failed += a.failed;
}

// Checkerboards: the same Monte Carlo check of the covariance on corners. Per draw a camera as
// above and kViews views of a 9×6 (inner corners) board of 20 mm squares tilted by 10–40°,
// detect_checkerboard_corners, calibrate_intrinsics (no bias correction: a corner's image is the
// image of the corner).
Checkerboard coverage_checkerboard() {
  Checkerboard board;
  board.inner_cols = 9;
  board.inner_rows = 6;
  board.square_m = 0.02;
  board.margin_m = 0.02;
  return board;
}

// The printed squares' outer corners (to keep inside the image) and the inner corners' centre.
std::vector<Eigen::Vector3d> checkerboard_outline(const Checkerboard& b) {
  const double s = b.square_m;
  return {{-s, -s, 0},
          {b.inner_cols * s, -s, 0},
          {-s, b.inner_rows * s, 0},
          {b.inner_cols * s, b.inner_rows * s, 0}};
}

Eigen::Vector3d checkerboard_centre(const Checkerboard& b) {
  return {0.5 * (b.inner_cols - 1) * b.square_m, 0.5 * (b.inner_rows - 1) * b.square_m, 0};
}

Coverage checkerboard_coverage(unsigned long long seed, int draws, int* views_failed) {
  const Checkerboard board = coverage_checkerboard();
  const std::vector<Eigen::Vector3d> outline = checkerboard_outline(board);
  const Eigen::Vector3d centre = checkerboard_centre(board);
  const std::vector<Eigen::Vector3d> corners = board.corners_in_board();
  std::mt19937_64 rng(seed * 1000 + 7);
  std::uniform_real_distribution<double> unit(0, 1);
  Coverage cov;
  for (int d = 0; d < draws; ++d) {
    const camera::Intrinsicsd truth = testkit::random_vga_camera(rng);
    std::vector<IntrinsicsView> views;
    for (int v = 0; v < kViews; ++v) {
      const double tilt = (10 + 30 * unit(rng)) * M_PI / 180;
      const Rigid3d cam_from_board =
          testkit::draw_board_pose(rng, truth, outline, centre, tilt, kWidth, kHeight);
      const auto image =
          sim::render(truth, kWidth, kHeight, {sim::PlanarObject{cam_from_board, board}},
                      sim::ImageFormation{}, rng());
      std::vector<Eigen::Vector2d> found;
      try {
        found = vision::detect_checkerboard_corners(image, board, opencv_corners()).corners_px;
      } catch (const std::exception&) {
        ++*views_failed;
        continue;
      }
      std::vector<Eigen::Vector2d> truth_px;
      for (const Eigen::Vector3d& c : corners)
        truth_px.push_back(truth.project(cam_from_board * c));
      IntrinsicsView iv;
      iv.name = "view" + std::to_string(v);
      for (size_t k : testkit::nearest_labels(found, truth_px)) iv.points.push_back(corners[k]);
      iv.pixels = found;
      views.push_back(iv);
    }
    if (views.size() < 3) continue;
    try {
      const IntrinsicsResult r = calibrate_intrinsics(views, kWidth, kHeight);
      cov.add({r.camera.px, r.camera.py, r.camera.u0, r.camera.v0, r.camera.kud, true}, truth,
              r.covariance);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "bench_intrinsics: checkerboard draw %d: ours failed: %s\n", d,
                   e.what());
    }
  }
  return cov;
}

// A board for the 5 MP speed case: its points (board frame), the outline to keep inside the image,
// its centre, the circle radius (0: corners) and the two detectors (empty: not found).
struct SpeedBoard {
  std::vector<Eigen::Vector3d> points, outline;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double circle_radius_m = 0;
  std::function<sim::PlanarObject(const Rigid3d&)> object;
  std::function<std::vector<Eigen::Vector2d>(const vpImage<unsigned char>&)> ours, opencv;
};

// 5 MP speed (issue 13: "10 images of a 5 MP auxiliary camera took 96 s"): kViews views of `board`
// rendered at 2592×1944 (px = 2000: the circles' images stay within findCirclesGrid's default
// blob area), detected and calibrated ours and OpenCV's way, timed side by side; keys
// *_5mp<suffix>, the times per set of kViews images.
void speed_5mp(unsigned long long seed, const SpeedBoard& board, const std::string& suffix,
               nlohmann::json& report) {
  constexpr unsigned kW = 2592, kH = 1944;
  camera::Intrinsicsd truth;
  truth.px = 2000;
  truth.py = 2006;
  truth.u0 = 1300;
  truth.v0 = 968;
  truth.kud = -0.05;
  truth.kdu = 0;
  std::mt19937_64 rng(seed * 1000 + 5);
  std::uniform_real_distribution<double> unit(0, 1);
  std::vector<IntrinsicsView> ours_views, cv_views;
  double ours_detect = 0, cv_detect = 0;
  int failed = 0;
  for (int v = 0; v < kViews; ++v) {
    const double tilt = 40 * M_PI / 180 * (0.5 + 0.5 * unit(rng));
    const Rigid3d cam_from_board =
        testkit::draw_board_pose(rng, truth, board.outline, board.centre, tilt, kW, kH);
    const auto image =
        sim::render(truth, kW, kH, {board.object(cam_from_board)}, sim::ImageFormation{}, rng());
    std::vector<Eigen::Vector2d> truth_px;
    for (const Eigen::Vector3d& p : board.points)
      truth_px.push_back(truth.project(cam_from_board * p));
    auto t0 = Clock::now();
    const std::vector<Eigen::Vector2d> ours_c = board.ours(image);
    ours_detect += since(t0);
    t0 = Clock::now();
    const std::vector<Eigen::Vector2d> cv_c = board.opencv(image);
    cv_detect += since(t0);
    if (ours_c.empty() || cv_c.empty()) {
      std::fprintf(stderr, "bench_intrinsics: 5 MP%s view %d: %s\n", suffix.c_str(), v,
                   ours_c.empty() ? "ours: no board" : "OpenCV: no board");
      ++failed;
      continue;
    }
    for (const auto* found : {&ours_c, &cv_c}) {
      IntrinsicsView iv;
      iv.name = "view" + std::to_string(v);
      iv.circle_radius_m = board.circle_radius_m;
      for (size_t k : testkit::nearest_labels(*found, truth_px))
        iv.points.push_back(board.points[k]);
      iv.pixels = *found;
      (found == &ours_c ? ours_views : cv_views).push_back(iv);
    }
  }
  double ours_calib = NAN, cv_calib = NAN;
  Estimate ours, cvr;
  if (ours_views.size() >= 3) {
    auto t0 = Clock::now();
    try {
      const IntrinsicsResult r = calibrate_intrinsics(ours_views, kW, kH);
      ours = {r.camera.px, r.camera.py, r.camera.u0, r.camera.v0, r.camera.kud, true};
    } catch (const std::exception& e) {
      std::fprintf(stderr, "bench_intrinsics: 5 MP%s: ours failed: %s\n", suffix.c_str(), e.what());
    }
    ours_calib = since(t0);
    std::vector<std::vector<cv::Point3f>> obj;
    std::vector<std::vector<cv::Point2f>> img;
    for (const IntrinsicsView& iv : cv_views) {
      obj.emplace_back();
      img.emplace_back();
      for (size_t k = 0; k < iv.points.size(); ++k) {
        obj.back().emplace_back(static_cast<float>(iv.points[k].x()),
                                static_cast<float>(iv.points[k].y()), 0.f);
        img.back().emplace_back(static_cast<float>(iv.pixels[k].x()),
                                static_cast<float>(iv.pixels[k].y()));
      }
    }
    t0 = Clock::now();
    cv::Mat k, dist;
    std::vector<cv::Mat> rv, tv;
    cv::calibrateCamera(obj, img, cv::Size(kW, kH), k, dist, rv, tv,
                        cv::CALIB_FIX_K2 | cv::CALIB_FIX_K3 | cv::CALIB_ZERO_TANGENT_DIST);
    cv_calib = since(t0);
    cvr = {k.at<double>(0, 0), k.at<double>(1, 1), k.at<double>(0, 2),
           k.at<double>(1, 2), dist.at<double>(0), true};
  }
  const std::string x = "_5mp" + suffix;
  report["ours_calibration_s" + x] = ours_calib;
  report["opencv_calibration_s" + x] = cv_calib;
  report["ours_detect_s" + x] = ours_detect;
  report["opencv_detect_s" + x] = cv_detect;
  report["ratio_calibration_s_vs_opencv" + x] = ours_calib / cv_calib;
  report["ratio_detect_s_vs_opencv" + x] = ours_detect / cv_detect;
  report["ratio_total_s_vs_opencv" + x] = (ours_calib + ours_detect) / (cv_calib + cv_detect);
  report["views_used" + x] = static_cast<int>(ours_views.size());
  report["views_failed" + x] = failed;
  report["ours_focal_err_px" + x] = ours.ok ? errors(ours, truth).focal : NAN;
  report["opencv_focal_err_px" + x] = cvr.ok ? errors(cvr, truth).focal : NAN;
  report["ours_pp_err_px" + x] = ours.ok ? errors(ours, truth).pp : NAN;
  report["opencv_pp_err_px" + x] = cvr.ok ? errors(cvr, truth).pp : NAN;
}

// The two 5 MP boards: the circle grid of the VGA draws (ours detect_circle_grid, OpenCV
// findCirclesGrid) and the 9×6 checkerboard of the coverage check (ours
// detect_checkerboard_corners, OpenCV findChessboardCorners at full resolution with its default
// flags and cornerSubPix in an 11×11 window, as OpenCV's calibration sample does).
void speed_5mp_boards(unsigned long long seed, const DotTarget& target,
                      const vision::CircleGrid& grid, const Checkerboard& checker,
                      nlohmann::json& report) {
  SpeedBoard circles;
  circles.points = target.dots_in_target();
  circles.outline = circles.points;
  circles.centre = target.centre_in_target();
  circles.circle_radius_m = 0.5 * grid.diameter_m;
  circles.object = [&](const Rigid3d& m) { return sim::PlanarObject{m, target}; };
  circles.ours = [&](const vpImage<unsigned char>& image) {
    try {
      return vision::detect_circle_grid(image, grid).centres_px;
    } catch (const std::exception&) {
      return std::vector<Eigen::Vector2d>{};
    }
  };
  circles.opencv = [&](const vpImage<unsigned char>& image) {
    const cv::Mat m = as_mat(image);
    std::vector<cv::Point2f> c;
    std::vector<Eigen::Vector2d> out;
    if (cv::findCirclesGrid(m, cv::Size(target.cols, target.rows), c,
                            cv::CALIB_CB_SYMMETRIC_GRID) &&
        static_cast<int>(c.size()) == target.num_dots())
      for (const cv::Point2f& p : c) out.emplace_back(p.x, p.y);
    return out;
  };
  speed_5mp(seed, circles, "", report);
  SpeedBoard board;
  board.points = checker.corners_in_board();
  board.outline = checkerboard_outline(checker);
  board.centre = checkerboard_centre(checker);
  board.object = [&](const Rigid3d& m) { return sim::PlanarObject{m, checker}; };
  board.ours = [&](const vpImage<unsigned char>& image) {
    try {
      return vision::detect_checkerboard_corners(image, checker, opencv_corners()).corners_px;
    } catch (const std::exception&) {
      return std::vector<Eigen::Vector2d>{};
    }
  };
  board.opencv = [&](const vpImage<unsigned char>& image) {
    const cv::Mat m = as_mat(image);
    std::vector<cv::Point2f> c;
    std::vector<Eigen::Vector2d> out;
    if (cv::findChessboardCorners(m, cv::Size(checker.inner_cols, checker.inner_rows), c)) {
      cv::cornerSubPix(
          m, c, cv::Size(11, 11), cv::Size(-1, -1),
          cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 0.001));
      for (const cv::Point2f& p : c) out.emplace_back(p.x, p.y);
    }
    return out;
  };
  speed_5mp(seed, board, "_checkerboard", report);
}

// Takes this benchmark's own options (--blur-px X, --views N) out of argv, leaving the common ones
// to bench::parse_args; exits with status 2 on a bad value.
void own_options(int& argc, char** argv, double* blur_px, int* views) {
  int out = 1;
  for (int i = 1; i < argc; ++i) {
    const bool blur = !std::strcmp(argv[i], "--blur-px"), nv = !std::strcmp(argv[i], "--views");
    if (!blur && !nv) {
      argv[out++] = argv[i];
      continue;
    }
    if (i + 1 >= argc) {
      std::fprintf(stderr, "bench_intrinsics: %s needs a value\n", argv[i]);
      std::exit(2);
    }
    char* end = nullptr;
    const double v = std::strtod(argv[i + 1], &end);
    if (end == argv[i + 1] || *end || !(v >= 0) || (nv && (v < 3 || v != std::floor(v)))) {
      std::fprintf(stderr, "bench_intrinsics: bad value for %s: \"%s\"\n", argv[i], argv[i + 1]);
      std::exit(2);
    }
    if (blur) *blur_px = v;
    if (nv) *views = static_cast<int>(v);
    ++i;
  }
  argc = out;
}

}  // namespace

int main(int argc, char** argv) {
  double blur_px = -1;  // < 0: the renderer's default
  int views = kViews;
  own_options(argc, argv, &blur_px, &views);
  const bench::Args args = bench::parse_args("bench_intrinsics", argc, argv);
  sim::ImageFormation formation;
  if (blur_px >= 0) formation.blur_sigma_px = blur_px;
  const int draws = args.frames ? static_cast<int>(*args.frames) : (args.quick ? 2 : 6);
  const unsigned long long seed = args.seed ? *args.seed : 2026;
  const int level_deg[3] = {20, 40, 60};
  const DotTarget target = testkit::plain_circle_grid(7, 9, 0.02, 0.012);
  const vision::CircleGrid grid = testkit::circle_grid_of(target);
  const double radius_m = 0.5 * grid.diameter_m;

  nlohmann::json report;
  Level all;
  for (int deg : level_deg) {
    Level lv;
    std::mt19937_64 rng(seed * 1000 + static_cast<unsigned long long>(deg));
    std::uniform_real_distribution<double> unit(0, 1);
    for (int d = 0; d < draws; ++d) {
      const camera::Intrinsicsd truth = testkit::random_vga_camera(rng);
      std::vector<IntrinsicsView> ours_views, cv_views;
      std::vector<std::vector<cv::Point3f>> obj;
      std::vector<std::vector<cv::Point2f>> img;
      double ours_detect = 0, cv_detect = 0;
      std::vector<std::vector<Eigen::Vector2d>> ours_true_px;  // per view, per centre
      std::vector<Rigid3d> crb_poses;  // the views used, for the Cramér–Rao bound
      std::vector<std::vector<Eigen::Vector3d>> crb_points;
      std::vector<std::vector<Eigen::Matrix2d>> crb_info;
      for (int v = 0; v < views; ++v) {
        const double tilt = deg * M_PI / 180 * (0.5 + 0.5 * unit(rng));
        const Rigid3d cam_from_target = testkit::draw_board_pose(
            rng, truth, target.dots_in_target(), target.centre_in_target(), tilt, kWidth, kHeight);
        const std::vector<sim::PlanarObject> scene{sim::PlanarObject{cam_from_target, target}};
        const auto image = sim::render(truth, kWidth, kHeight, scene, formation, rng());
        const auto tc = sim::true_dot_centres(truth, cam_from_target, target);
        vision::CircleGridCentres ours_c;
        std::vector<cv::Point2f> cv_c;
        bool found = true;
        auto t0 = Clock::now();
        try {
          ours_c = vision::detect_circle_grid(image, grid);
        } catch (const std::exception&) {
          found = false;
        }
        ours_detect += since(t0);
        const cv::Mat m = as_mat(image);
        t0 = Clock::now();
        const bool cv_found = cv::findCirclesGrid(m, cv::Size(target.cols, target.rows), cv_c,
                                                  cv::CALIB_CB_SYMMETRIC_GRID);
        cv_detect += since(t0);
        if (!found || !cv_found || static_cast<int>(cv_c.size()) != target.num_dots()) {
          ++lv.views_failed;
          continue;
        }
        ++lv.views_used;
        IntrinsicsView iv;
        iv.name = "view" + std::to_string(v);
        iv.circle_radius_m = radius_m;
        std::vector<Eigen::Vector2d> ours_true, cv_true;
        label(ours_c.centres_px, tc, target, iv.points, iv.pixels, ours_true);
        ours_true_px.push_back(ours_true);
        ours_views.push_back(iv);
        std::vector<Eigen::Vector2d> tc_px;
        for (const vpImagePoint& p : tc) tc_px.emplace_back(p.get_u(), p.get_v());
        const std::vector<Eigen::Matrix2d> by_dot = bench::centre_information(
            truth, kWidth, kHeight, scene, formation, cam_from_target, target, tc_px);
        auto info_of = [&](const Eigen::Vector3d& p) {
          return by_dot[static_cast<size_t>(std::lround(p.y() / target.pitch_m)) * target.cols +
                        static_cast<size_t>(std::lround(p.x() / target.pitch_m))];
        };
        {
          std::vector<Eigen::Matrix2d> in_view_order;
          for (const Eigen::Vector3d& p : iv.points) in_view_order.push_back(info_of(p));
          crb_poses.push_back(cam_from_target);
          crb_points.push_back(iv.points);
          crb_info.push_back(in_view_order);
        }
        std::vector<Eigen::Vector2d> cv_px;
        for (const cv::Point2f& p : cv_c) cv_px.emplace_back(p.x, p.y);
        IntrinsicsView cvv;
        cvv.name = iv.name;
        label(cv_px, tc, target, cvv.points, cvv.pixels, cv_true);
        for (size_t k = 0; k < cv_px.size(); ++k)
          lv.opencv_centres.add(cvv.pixels[k] - cv_true[k], info_of(cvv.points[k]));
        cv_views.push_back(cvv);
        std::vector<cv::Point3f> o;
        std::vector<cv::Point2f> q;
        for (size_t k = 0; k < cvv.points.size(); ++k) {
          o.emplace_back(static_cast<float>(cvv.points[k].x()),
                         static_cast<float>(cvv.points[k].y()), 0.f);
          q.emplace_back(static_cast<float>(cvv.pixels[k].x()),
                         static_cast<float>(cvv.pixels[k].y()));
        }
        obj.push_back(o);
        img.push_back(q);
      }
      ++lv.draws;
      if (ours_views.size() < 3) {
        ++lv.ours.failed;
        ++lv.opencv.failed;
        ++lv.visp.failed;
        continue;
      }
      // Ours.
      Estimate ours;
      auto t0 = Clock::now();
      try {
        const IntrinsicsResult r = calibrate_intrinsics(ours_views, kWidth, kHeight);
        ours = {r.camera.px, r.camera.py, r.camera.u0, r.camera.v0, r.camera.kud, true};
        lv.ours_coverage.add(ours, truth, r.covariance);
        const Eigen::Matrix<double, 5, 5>& c = r.covariance;
        lv.ours_sigma.add({std::sqrt(0.5 * (c(0, 0) + c(1, 1))),
                           std::sqrt(0.5 * (c(2, 2) + c(3, 3))), std::sqrt(c(4, 4))});
        for (size_t v = 0; v < ours_views.size(); ++v) {
          for (size_t k = 0; k < ours_true_px[v].size(); ++k) {
            lv.ours_raw_centres.add(ours_views[v].pixels[k] - ours_true_px[v][k], crb_info[v][k]);
            lv.ours_centres.add(r.corrected_pixels[v][k] - ours_true_px[v][k], crb_info[v][k]);
          }
        }
      } catch (const std::exception& e) {
        std::fprintf(stderr, "bench_intrinsics: %d deg draw %d: ours failed: %s\n", deg, d,
                     e.what());
      }
      const double ours_s = since(t0);
      // Diagnostics: ours on the same centroids without the bias correction, and ours on the
      // exact images of the circle centres (what the estimator gives with perfect centres).
      Estimate raw, exact;
      try {
        std::vector<IntrinsicsView> rv = ours_views, ev = ours_views;
        for (size_t v = 0; v < rv.size(); ++v) {
          rv[v].circle_radius_m = 0;
          ev[v].circle_radius_m = 0;
          ev[v].pixels = ours_true_px[v];
        }
        const IntrinsicsResult r = calibrate_intrinsics(rv, kWidth, kHeight);
        raw = {r.camera.px, r.camera.py, r.camera.u0, r.camera.v0, r.camera.kud, true};
        const IntrinsicsResult e = calibrate_intrinsics(ev, kWidth, kHeight);
        exact = {e.camera.px, e.camera.py, e.camera.u0, e.camera.v0, e.camera.kud, true};
      } catch (const std::exception& e) {
        std::fprintf(stderr, "bench_intrinsics: %d deg draw %d: a diagnostic failed: %s\n", deg, d,
                     e.what());
      }
      // OpenCV.
      Estimate cvr;
      t0 = Clock::now();
      try {
        cv::Mat k, dist;
        std::vector<cv::Mat> rv, tv;
        cv::calibrateCamera(obj, img, cv::Size(kWidth, kHeight), k, dist, rv, tv,
                            cv::CALIB_FIX_K2 | cv::CALIB_FIX_K3 | cv::CALIB_ZERO_TANGENT_DIST);
        cvr = {k.at<double>(0, 0), k.at<double>(1, 1), k.at<double>(0, 2),
               k.at<double>(1, 2), dist.at<double>(0), true};
      } catch (const std::exception& e) {
        std::fprintf(stderr, "bench_intrinsics: %d deg draw %d: OpenCV failed: %s\n", deg, d,
                     e.what());
      }
      const double cv_s = since(t0);
      // ViSP on OpenCV's centres.
      Estimate vr;
      t0 = Clock::now();
      try {
        std::vector<vpCalibration> table(cv_views.size());
        for (size_t v = 0; v < cv_views.size(); ++v) {
          table[v].clearPoint();
          for (size_t p = 0; p < cv_views[v].points.size(); ++p) {
            vpImagePoint ip(cv_views[v].pixels[p].y(), cv_views[v].pixels[p].x());
            table[v].addPoint(cv_views[v].points[p].x(), cv_views[v].points[p].y(), 0, ip);
          }
        }
        vpCameraParameters cam(600, 600, 320, 240);
        double err = 0;
        vpCalibration::setLambda(0.5);
        if (vpCalibration::computeCalibrationMulti(vpCalibration::CALIB_VIRTUAL_VS_DIST, table, cam,
                                                   err, false) == 0) {
          const camera::Intrinsicsd c = vision::from_visp(cam);
          vr = {c.px, c.py, c.u0, c.v0, c.kud, std::isfinite(c.px) && std::isfinite(c.kud)};
        }
      } catch (const std::exception& e) {
        std::fprintf(stderr, "bench_intrinsics: %d deg draw %d: ViSP failed: %s\n", deg, d,
                     e.what());
      }
      const double visp_s = since(t0);
      ours.ok ? lv.ours.add(errors(ours, truth)) : void(++lv.ours.failed);
      cvr.ok ? lv.opencv.add(errors(cvr, truth)) : void(++lv.opencv.failed);
      vr.ok ? lv.visp.add(errors(vr, truth)) : void(++lv.visp.failed);
      raw.ok ? lv.ours_raw.add(errors(raw, truth)) : void(++lv.ours_raw.failed);
      exact.ok ? lv.exact.add(errors(exact, truth)) : void(++lv.exact.failed);
      {
        const Eigen::Matrix<double, 5, 5> c =
            bench::crb_intrinsics(truth, crb_poses, crb_points, crb_info);
        lv.crb.add({std::sqrt(0.5 * (c(0, 0) + c(1, 1))), std::sqrt(0.5 * (c(2, 2) + c(3, 3))),
                    std::sqrt(c(4, 4))});
      }
      if (ours_views.size() == static_cast<size_t>(views)) {
        lv.ours_calib_s += ours_s;
        lv.opencv_calib_s += cv_s;
        lv.visp_calib_s += visp_s;
        lv.ours_detect_s += ours_detect;
        lv.opencv_detect_s += cv_detect;
        ++lv.timed_sets;
      }
      std::fprintf(stderr,
                   "bench_intrinsics: %d deg draw %d: %zu views; focal err ours %.3f opencv %.3f "
                   "visp %.3f; pp err ours %.3f opencv %.3f\n",
                   deg, d, ours_views.size(), errors(ours, truth).focal, errors(cvr, truth).focal,
                   errors(vr, truth).focal, errors(ours, truth).pp, errors(cvr, truth).pp);
    }
    put(report, "_" + std::to_string(deg) + "deg", lv);
    all.ours_coverage.merge(lv.ours_coverage);
    merge(all.ours, lv.ours);
    merge(all.opencv, lv.opencv);
    merge(all.visp, lv.visp);
    merge(all.ours_raw, lv.ours_raw);
    merge(all.exact, lv.exact);
    merge(all.crb, lv.crb);
    merge(all.ours_sigma, lv.ours_sigma);
    all.ours_centres.merge(lv.ours_centres);
    all.ours_raw_centres.merge(lv.ours_raw_centres);
    all.opencv_centres.merge(lv.opencv_centres);
    all.views_used += lv.views_used;
    all.views_failed += lv.views_failed;
    all.draws += lv.draws;
    all.ours_calib_s += lv.ours_calib_s;
    all.opencv_calib_s += lv.opencv_calib_s;
    all.visp_calib_s += lv.visp_calib_s;
    all.ours_detect_s += lv.ours_detect_s;
    all.opencv_detect_s += lv.opencv_detect_s;
    all.timed_sets += lv.timed_sets;
  }
  put(report, "", all);
  int checker_failed = 0;
  checkerboard_coverage(seed, 3 * draws, &checker_failed).put(report, "ours_checkerboard_", "");
  report["checkerboard_views_failed"] = checker_failed;
  speed_5mp_boards(seed, target, grid, coverage_checkerboard(), report);
  const double sets = all.timed_sets ? all.timed_sets : NAN;
  report["ours_calibration_s"] = all.ours_calib_s / sets;
  report["opencv_calibration_s"] = all.opencv_calib_s / sets;
  report["visp_calibration_s"] = all.visp_calib_s / sets;
  report["ours_detect_s"] = all.ours_detect_s / sets;
  report["opencv_detect_s"] = all.opencv_detect_s / sets;
  report["ratio_calibration_s_vs_opencv"] = all.ours_calib_s / all.opencv_calib_s;
  report["ratio_total_s_vs_opencv"] =
      (all.ours_calib_s + all.ours_detect_s) / (all.opencv_calib_s + all.opencv_detect_s);
  report["timed_sets"] = all.timed_sets;
  report["views_per_draw"] = views;
  if (blur_px >= 0) report["render_blur_px"] = blur_px;
  report["image_size"] = std::to_string(kWidth) + "x" + std::to_string(kHeight);
  report["seed"] = seed;
  return bench::emit("bench_intrinsics", report, args.out_path);
}
