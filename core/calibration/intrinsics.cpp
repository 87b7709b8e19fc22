#include "core/calibration/intrinsics.hpp"

#include <ceres/ceres.h>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <opencv2/calib3d.hpp>

#include "core/calibration/pose_parameters.hpp"
#include "core/common/error.hpp"
#include "core/vision/circle_bias.hpp"

namespace omni {
namespace {

struct IntrinsicsCost {
  Eigen::Vector3d x;
  Eigen::Vector2d uv;
  template <typename T>
  bool operator()(const T* k, const T* pose, T* r) const {
    const Vec3<T> p = apply_pose(pose, x.cast<T>().eval());
    const Eigen::Matrix<T, 2, 1> pr = camera::Intrinsics<T>::from_parameters(k).project(p);
    r[0] = pr.x() - T(uv.x());
    r[1] = pr.y() - T(uv.y());
    return true;
  }
};

// One residual block per point, on the intrinsics `k` and each view's pose; returns the number
// of residuals.
int add_residuals(const std::vector<IntrinsicsView>& views, double* k,
                  std::vector<std::array<double, 6>>& poses, ceres::Problem& problem) {
  int n_res = 0;
  for (size_t v = 0; v < views.size(); ++v)
    for (size_t p = 0; p < views[v].points.size(); ++p) {
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<IntrinsicsCost, 2, 5, 6>(
                                   new IntrinsicsCost{views[v].points[p], views[v].pixels[p]}),
                               nullptr, k, poses[v].data());
      n_res += 2;
    }
  return n_res;
}

// σ̂²·(JᵀJ)⁻¹ of the intrinsics block, σ̂² = Σe²/(residuals − parameters). J is evaluated with
// its columns in our own order (k, then each view's pose): ceres::Covariance orders the blocks
// by their addresses, and so rounds differently from one heap layout to the next.
Eigen::Matrix<double, 5, 5> covariance_of(ceres::Problem& problem, double* k,
                                          std::vector<std::array<double, 6>>& poses, double sq_sum,
                                          int n_res) {
  const int n_par = 5 + 6 * static_cast<int>(poses.size());
  const double sigma2 = n_res > n_par ? sq_sum / (n_res - n_par) : 0.0;
  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks.push_back(k);
  for (auto& pose : poses) eo.parameter_blocks.push_back(pose.data());
  eo.apply_loss_function = false;
  ceres::CRSMatrix crs;
  problem.Evaluate(eo, nullptr, nullptr, nullptr, &crs);
  Eigen::MatrixXd jtj = Eigen::MatrixXd::Zero(n_par, n_par);
  for (int r = 0; r < crs.num_rows; ++r) {
    for (int i = crs.rows[r]; i < crs.rows[r + 1]; ++i) {
      for (int j = crs.rows[r]; j < crs.rows[r + 1]; ++j) {
        jtj(crs.cols[i], crs.cols[j]) += crs.values[i] * crs.values[j];
      }
    }
  }
  // Not observable: a direction of (near) zero information after Jacobi scaling (pixels, metres
  // and radians differ by ten orders of magnitude here), below Ceres's default
  // min_reciprocal_condition_number (1e-14).
  const Eigen::VectorXd d = jtj.diagonal();
  if (!(d.minCoeff() > 0)) {
    throw CalibrationError(
        "intrinsics: the intrinsics are not observable from these images (vary the board's "
        "tilt and position)");
  }
  const Eigen::VectorXd s = d.cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd scaled = s.asDiagonal() * jtj * s.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(scaled);
  const double lo = eig.eigenvalues().minCoeff(), hi = eig.eigenvalues().maxCoeff();
  if (eig.info() != Eigen::Success || !(hi > 0) || !(lo > 1e-14 * hi)) {
    throw CalibrationError(
        "intrinsics: the intrinsics are not observable from these images (vary the board's "
        "tilt and position)");
  }
  // Only the intrinsics' block of the inverse: the first five rows of V Λ⁻¹ Vᵀ. (The whole
  // inverse is a 65×65 product that Eigen hands to OpenMP, which on a loaded machine cost 5–25 ms
  // against 1 ms for everything else here.)
  const Eigen::MatrixXd v5 = eig.eigenvectors().topRows<5>();
  const Eigen::Matrix<double, 5, 5> block =
      v5 * eig.eigenvalues().cwiseInverse().asDiagonal() * v5.transpose();
  const Eigen::Matrix<double, 5, 1> s5 = s.head<5>();
  return s5.asDiagonal() * block * s5.asDiagonal() * sigma2;
}

// OpenCV's calibrateCamera on `views` (k1 only, the same model as kud): the start of our
// refinement. Checks the views (InvalidArgument, CalibrationError with the reason).
IntrinsicsResult opencv_start(const std::vector<IntrinsicsView>& views, unsigned width,
                              unsigned height) {
  if (width == 0 || height == 0) throw InvalidArgument("calibrate_intrinsics: zero image size");
  if (views.size() < 3) {
    throw CalibrationError("intrinsics: " + std::to_string(views.size()) +
                           " images, at least 3 board images are needed (Zhang's method)");
  }
  std::vector<std::vector<cv::Point3f>> obj;
  std::vector<std::vector<cv::Point2f>> img;
  for (const IntrinsicsView& v : views) {
    if (v.points.size() != v.pixels.size()) {
      throw InvalidArgument("intrinsics: image '" + v.name +
                            "': points and pixels differ in number");
    }
    if (v.points.size() < 6) {
      throw CalibrationError("intrinsics: image '" + v.name + "' has " +
                             std::to_string(v.points.size()) + " points, at least 6 are needed");
    }
    std::vector<cv::Point3f> o;
    std::vector<cv::Point2f> i;
    for (size_t k = 0; k < v.points.size(); ++k) {
      if (std::abs(v.points[k].z()) > 1e-12) {
        throw InvalidArgument("intrinsics: image '" + v.name + "': board points must have z = 0");
      }
      if (!v.pixels[k].allFinite()) {
        throw InvalidArgument("intrinsics: image '" + v.name + "': non-finite pixel");
      }
      o.emplace_back(static_cast<float>(v.points[k].x()), static_cast<float>(v.points[k].y()), 0.f);
      i.emplace_back(static_cast<float>(v.pixels[k].x()), static_cast<float>(v.pixels[k].y()));
    }
    obj.push_back(std::move(o));
    img.push_back(std::move(i));
  }
  cv::Mat k_cv, dist;
  std::vector<cv::Mat> rvecs, tvecs;
  try {
    cv::calibrateCamera(obj, img, cv::Size(static_cast<int>(width), static_cast<int>(height)), k_cv,
                        dist, rvecs, tvecs,
                        cv::CALIB_FIX_K2 | cv::CALIB_FIX_K3 | cv::CALIB_ZERO_TANGENT_DIST);
  } catch (const cv::Exception& e) {
    throw CalibrationError(std::string("intrinsics: cv::calibrateCamera failed: ") + e.what());
  }
  const double k[5] = {k_cv.at<double>(0, 0), k_cv.at<double>(1, 1), k_cv.at<double>(0, 2),
                       k_cv.at<double>(1, 2), dist.at<double>(0)};
  IntrinsicsResult out;
  out.width = width;
  out.height = height;
  out.camera = camera::Intrinsicsd::from_parameters(k);
  for (size_t v = 0; v < views.size(); ++v) {
    std::array<double, 6> pose;
    for (int i = 0; i < 3; ++i) {
      pose[i] = rvecs[v].at<double>(i);
      pose[3 + i] = tvecs[v].at<double>(i);
    }
    out.cam_from_board.push_back(pose_from_parameters(pose.data()));
  }
  return out;
}

// Refines `views` from `start` (OpenCV's solution, or a bias round's of nearly the same data).
// Without `finish` only the camera, the poses and the RMS are computed (a bias round needs no
// more); with it also kdu's fit, the per-image RMS and the covariance.
IntrinsicsResult calibrate_once(const std::vector<IntrinsicsView>& views, unsigned width,
                                unsigned height, const IntrinsicsResult& start, bool finish) {
  const camera::Intrinsicsd& c = start.camera;
  double k[5] = {c.px, c.py, c.u0, c.v0, c.kud};
  std::vector<std::array<double, 6>> poses;
  for (const Rigid3d& m : start.cam_from_board) poses.push_back(pose_parameters(m));
  ceres::Problem problem;
  const int n_res = add_residuals(views, k, poses, problem);
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_SCHUR;
  so.max_num_iterations = 100;
  // The start is a solution of (nearly) the same problem: Gauss-Newton steps from the first
  // iteration (Ceres's default radius, 1e4, took 8-15 iterations to 1e-14 instead of 3-9).
  so.initial_trust_region_radius = 1e8;
  // A bias round's fit only sets the next corrections (which move by far less than a
  // thousandth of a pixel when the model moves by 1e-10 of itself); the last fit is the result.
  so.function_tolerance = finish ? 1e-14 : 1e-10;
  so.parameter_tolerance = finish ? 1e-14 : 1e-10;
  // One thread: Ceres sums the threads' partial gradients in the order they finish, so two
  // threads give results that differ from run to run in the ninth digit; the same images must
  // give the same camera.
  so.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  // A fit that ran out of iterations is not a minimum: its camera and covariance would be
  // reported as if it were.
  if (!std::isfinite(summary.final_cost) || summary.termination_type != ceres::CONVERGENCE) {
    throw CalibrationError("intrinsics: the refinement did not converge (" + summary.message +
                           "): check the board file's size and the detected points");
  }
  IntrinsicsResult out;
  out.width = width;
  out.height = height;
  out.camera = camera::Intrinsicsd::from_parameters(k);
  out.camera.check();
  // The model must describe every corner it was fitted to: a corner beyond the monotonic radius
  // lies where the one-term model folds back.
  const double r_mono = out.camera.monotonic_radius();
  double r_worst = 0;
  std::string worst_image;
  std::vector<Eigen::Vector2d> corners;
  for (size_t v = 0; v < views.size(); ++v)
    for (size_t p = 0; p < views[v].points.size(); ++p) {
      const Eigen::Vector3d pc = apply_pose(poses[v].data(), views[v].points[p]);
      const double r = std::hypot(pc.x() / pc.z(), pc.y() / pc.z());
      if (r > r_worst) {
        r_worst = r;
        worst_image = views[v].name;
      }
      corners.push_back(views[v].pixels[p]);
    }
  if (!(r_worst < r_mono)) {
    throw CalibrationError(
        "intrinsics: the fitted distortion kud = " + std::to_string(out.camera.kud) +
        " folds back at normalised radius " + std::to_string(r_mono) + " (" +
        std::to_string(out.camera.monotonic_radius_distorted() * out.camera.px) +
        " px from the principal point) but image '" + worst_image + "' has a corner at radius " +
        std::to_string(r_worst) +
        ": the one-term model cannot describe this lens there (keep the board away from the "
        "image corners, or use a model with more terms)");
  }
  if (finish) {
    out.kdu_fit = camera::fit_kdu(camera::Camera{"", out.camera, width, height});
    out.camera.kdu = out.kdu_fit.kdu;
    out.kdu_round_trip_at_corners = camera::kdu_round_trip(out.camera, corners);
  }
  double total = 0;
  for (size_t v = 0; v < views.size(); ++v) {
    double sq = 0;
    for (size_t p = 0; p < views[v].points.size(); ++p) {
      const Eigen::Vector3d pc = apply_pose(poses[v].data(), views[v].points[p]);
      sq += (out.camera.project(pc) - views[v].pixels[p]).squaredNorm();
    }
    total += sq;
    // Per point (OpenCV's and ViSP's convention): √(Σ|e|²/N), N points.
    out.per_image_rms_px.push_back(std::sqrt(sq / views[v].points.size()));
    out.cam_from_board.push_back(pose_from_parameters(poses[v].data()));
  }
  out.rms_px = std::sqrt(total / (n_res / 2));
  if (finish) out.covariance = covariance_of(problem, k, poses, total, n_res);
  return out;
}

// Without distortion: (px, py, u0, v0), kud = 0.
struct PinholeCost {
  Eigen::Vector3d x;
  Eigen::Vector2d uv;
  template <typename T>
  bool operator()(const T* k, const T* pose, T* r) const {
    const T full[5] = {k[0], k[1], k[2], k[3], T(0)};
    return IntrinsicsCost{x, uv}(full, pose, r);
  }
};

// Refits `views` without distortion from a distorted solution (k, poses); returns the model and
// sets its RMS per point.
camera::Intrinsicsd fit_without_distortion(const std::vector<IntrinsicsView>& views,
                                           const camera::Intrinsicsd& start,
                                           const std::vector<Rigid3d>& cam_from_board,
                                           double* rms_px) {
  double k[4] = {start.px, start.py, start.u0, start.v0};
  std::vector<std::array<double, 6>> poses;
  for (const Rigid3d& m : cam_from_board) poses.push_back(pose_parameters(m));
  ceres::Problem problem;
  size_t n = 0;
  for (size_t v = 0; v < views.size(); ++v)
    for (size_t p = 0; p < views[v].points.size(); ++p, ++n) {
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<PinholeCost, 2, 4, 6>(
                                   new PinholeCost{views[v].points[p], views[v].pixels[p]}),
                               nullptr, k, poses[v].data());
    }
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_SCHUR;
  so.max_num_iterations = 100;
  so.initial_trust_region_radius = 1e8;  // it starts from the distorted solution
  // One thread: Ceres sums the threads' partial gradients in the order they finish, so two
  // threads give results that differ from run to run in the ninth digit; the same images must
  // give the same camera.
  so.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  if (!std::isfinite(summary.final_cost) || summary.termination_type != ceres::CONVERGENCE) {
    throw CalibrationError("intrinsics: the fit without distortion did not converge (" +
                           summary.message + ")");
  }
  *rms_px = std::sqrt(2 * summary.final_cost / static_cast<double>(n));
  return camera::Intrinsicsd{k[0], k[1], k[2], k[3], 0, 0};
}

}  // namespace

IntrinsicsResult calibrate_intrinsics(const std::vector<IntrinsicsView>& views, unsigned width,
                                      unsigned height, const CircleBiasOptions& bias) {
  bool circles = false;
  for (const IntrinsicsView& v : views) circles = circles || v.circle_radius_m > 0;
  // Circle views: OpenCV's solution is good enough to compute the first corrections from, so
  // the first refinement is the first round's.
  IntrinsicsResult r = opencv_start(views, width, height);
  if (!circles) r = calibrate_once(views, width, height, r, true);
  std::vector<IntrinsicsView> corrected = views;
  if (circles) {
    if (bias.max_rounds < 1 || !(bias.tolerance_px > 0)) {
      throw InvalidArgument(
          "intrinsics: CircleBiasOptions needs max_rounds >= 1, tolerance_px > 0");
    }
    // Calibrate, correct every centroid by its bias under the current model and pose, calibrate
    // again from the measured centroids so corrected; the corrections converge in a few rounds
    // (the bias is a small, smooth function of the model).
    std::vector<std::vector<Eigen::Vector2d>> correction(views.size());
    std::vector<double> changes;
    for (int round = 0; round < bias.max_rounds; ++round) {
      double change = 0;
      for (size_t v = 0; v < views.size(); ++v) {
        correction[v].resize(views[v].points.size(), Eigen::Vector2d::Zero());
        if (!(views[v].circle_radius_m > 0)) continue;
        for (size_t p = 0; p < views[v].points.size(); ++p) {
          const Eigen::Vector2d b = vision::centroid_bias_px(
              r.camera, r.cam_from_board[v], views[v].points[p], views[v].circle_radius_m);
          change = std::max(change, (b - correction[v][p]).norm());
          correction[v][p] = b;
          corrected[v].pixels[p] = views[v].pixels[p] - b;
        }
      }
      changes.push_back(change);
      // Each round starts from the round before: the centres moved by a small fraction of a
      // pixel, so the optimum moved little and the closed-form start is not needed again.
      const bool last = change < bias.tolerance_px || round + 1 == bias.max_rounds;
      r = calibrate_once(corrected, width, height, r, last);
      if (last) break;
    }
    r.bias_round_change_px = changes;
    for (const IntrinsicsView& v : corrected) r.corrected_pixels.push_back(v.pixels);
  }
  r.without_distortion =
      fit_without_distortion(corrected, r.camera, r.cam_from_board, &r.without_distortion_rms_px);
  return r;
}

Eigen::Matrix<double, 5, 5> intrinsics_covariance(const std::vector<IntrinsicsView>& views,
                                                  const camera::Intrinsicsd& camera,
                                                  const std::vector<Rigid3d>& cam_from_board) {
  if (views.size() != cam_from_board.size()) {
    throw InvalidArgument("intrinsics_covariance: one pose per view is needed");
  }
  double k[5] = {camera.px, camera.py, camera.u0, camera.v0, camera.kud};
  std::vector<std::array<double, 6>> poses;
  for (const Rigid3d& m : cam_from_board) poses.push_back(pose_parameters(m));
  ceres::Problem problem;
  const int n_res = add_residuals(views, k, poses, problem);
  double total = 0;
  for (size_t v = 0; v < views.size(); ++v)
    for (size_t p = 0; p < views[v].points.size(); ++p) {
      total += (camera.project(cam_from_board[v] * views[v].points[p]) - views[v].pixels[p])
                   .squaredNorm();
    }
  return covariance_of(problem, k, poses, total, n_res);
}

}  // namespace omni
