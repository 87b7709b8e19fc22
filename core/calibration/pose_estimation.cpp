// Board/target pose by PnP (OpenCV) refined on the reprojection error in ViSP's model (Ceres).
#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "core/calibration/paper_method.hpp"
#include "core/calibration/pose_parameters.hpp"
#include "core/common/error.hpp"

namespace omni {
namespace {

struct PointReprojection {
  PointReprojection(const PinholeKud& cam, const Eigen::Vector3d& X, const Eigen::Vector2d& uv)
      : k(cam.parameters()), X(X), uv(uv) {}
  template <typename T>
  bool operator()(const T* pose, T* r) const {
    const Vec3<T> p = apply_pose(pose, Vec3<T>(T(X.x()), T(X.y()), T(X.z())));
    const T kk[5] = {T(k[0]), T(k[1]), T(k[2]), T(k[3]), T(k[4])};
    const Eigen::Matrix<T, 2, 1> pr = project_point<T>(kk, p);
    r[0] = pr.x() - uv.x();
    r[1] = pr.y() - uv.y();
    return true;
  }
  std::array<double, 5> k;
  Eigen::Vector3d X;
  Eigen::Vector2d uv;
};

}  // namespace

Rigid3d pose_from_points(const PinholeKud& cam, const std::vector<Eigen::Vector3d>& points,
                         const std::vector<Eigen::Vector2d>& pixels, double* rms_px) {
  if (points.size() != pixels.size()) {
    throw InvalidArgument("pose_from_points: " + std::to_string(points.size()) + " points but " +
                          std::to_string(pixels.size()) + " pixels");
  }
  if (points.size() < 4) {
    throw CalibrationError("pose_from_points: " + std::to_string(points.size()) +
                           " points, at least 4 are needed");
  }
  std::vector<cv::Point3d> obj;
  std::vector<cv::Point2d> img;
  for (size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite() || !pixels[i].allFinite()) {
      throw InvalidArgument("pose_from_points: non-finite point " + std::to_string(i));
    }
    obj.emplace_back(points[i].x(), points[i].y(), points[i].z());
    const Eigen::Vector2d xn = normalized_from_pixel(cam, pixels[i]);
    img.emplace_back(xn.x(), xn.y());
  }
  cv::Mat rvec, tvec;
  const cv::Mat K = cv::Mat::eye(3, 3, CV_64F);
  bool ok = false;
  try {
    ok = cv::solvePnP(obj, img, K, cv::Mat(), rvec, tvec, false, cv::SOLVEPNP_ITERATIVE);
  } catch (const cv::Exception& e) {
    throw CalibrationError(std::string("pose_from_points: PnP failed: ") + e.what());
  }
  if (!ok) throw CalibrationError("pose_from_points: PnP found no pose");
  double pose[6] = {rvec.at<double>(0), rvec.at<double>(1), rvec.at<double>(2),
                    tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2)};
  ceres::Problem problem;
  for (size_t i = 0; i < points.size(); ++i) {
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<PointReprojection, 2, 6>(
                                 new PointReprojection(cam, points[i], pixels[i])),
                             nullptr, pose);
  }
  ceres::Solver::Options opts;
  opts.linear_solver_type = ceres::DENSE_QR;
  opts.max_num_iterations = 50;
  opts.function_tolerance = 1e-14;
  opts.parameter_tolerance = 1e-14;
  opts.gradient_tolerance = 1e-16;
  ceres::Solver::Summary summary;
  ceres::Solve(opts, &problem, &summary);
  if (!std::isfinite(summary.final_cost)) {
    throw CalibrationError("pose_from_points: refinement diverged");
  }
  if (rms_px) *rms_px = std::sqrt(2.0 * summary.final_cost / (2.0 * points.size()));
  const Rigid3d out = pose_from_parameters(pose);
  if (!(out.translation().z() > 0)) {
    throw CalibrationError("pose_from_points: the pose puts the points behind the camera");
  }
  return out;
}

}  // namespace omni
