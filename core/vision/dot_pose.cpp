// Pose from dots with bias correction, outliers and covariance (see dot_pose.hpp).
#include "core/vision/dot_pose.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>

#include "core/common/error.hpp"
#include "core/vision/circle_bias.hpp"

namespace omni::vision {
namespace {

Eigen::Matrix3d exp_so3(const Eigen::Vector3d& w) {
  const double th = w.norm();
  if (th < 1e-12) return Eigen::Matrix3d::Identity() + skew(w);
  return Eigen::AngleAxisd(th, w / th).toRotationMatrix();
}

// Residual and Jacobian of one point: pixel(p) − uv, p = R·X + t, left perturbation.
void point_jacobian(const vpCameraParameters& cam, double kud, const Eigen::Vector3d& p,
                    Eigen::Matrix<double, 2, 6>& j, Eigen::Vector2d& pix) {
  const double iz = 1.0 / p.z();
  const double x = p.x() * iz, y = p.y() * iz;
  const double r2 = x * x + y * y;
  const double s = 1.0 + kud * r2;
  pix = {cam.get_u0() + cam.get_px() * x * s, cam.get_v0() + cam.get_py() * y * s};
  Eigen::Matrix2d d_uv_xy;
  d_uv_xy << cam.get_px() * (s + 2 * kud * x * x), cam.get_px() * 2 * kud * x * y,
      cam.get_py() * 2 * kud * x * y, cam.get_py() * (s + 2 * kud * y * y);
  Eigen::Matrix<double, 2, 3> d_xy_p;
  d_xy_p << iz, 0, -x * iz, 0, iz, -y * iz;
  const Eigen::Matrix<double, 2, 3> d_uv_p = d_uv_xy * d_xy_p;
  j.leftCols<3>() = d_uv_p;  // ∂pixel/∂δt; the caller fills ∂pixel/∂δr
  j.rightCols<3>().setZero();
}

double kud_of(const vpCameraParameters& cam) {
  return cam.get_projModel() == vpCameraParameters::perspectiveProjWithDistortion ? cam.get_kud()
                                                                                  : 0.0;
}

}  // namespace

void PoseOptions::Check() const {
  if (bias_iterations < 0) throw InvalidArgument("PoseOptions.bias_iterations must be >= 0");
  if (!(sigma_px >= 0)) throw InvalidArgument("PoseOptions.sigma_px must be >= 0");
  if (!(outlier_min_px > 0)) throw InvalidArgument("PoseOptions.outlier_min_px must be > 0");
  if (!(outlier_sigmas > 0)) throw InvalidArgument("PoseOptions.outlier_sigmas must be > 0");
  if (min_dots < 4) throw InvalidArgument("PoseOptions.min_dots must be >= 4");
  if (max_iterations < 1) throw InvalidArgument("PoseOptions.max_iterations must be >= 1");
}

Rigid3d refine_pose(const vpCameraParameters& cam, const std::vector<Eigen::Vector3d>& X,
                    const std::vector<Eigen::Vector2d>& uv, Rigid3d T, int max_iterations,
                    Eigen::VectorXd* residuals, Eigen::MatrixXd* jacobian) {
  const double kud = kud_of(cam);
  const size_t n = X.size();
  auto evaluate = [&](const Rigid3d& pose, Eigen::Matrix<double, 6, 6>* jtj,
                      Eigen::Matrix<double, 6, 1>* jtr, Eigen::VectorXd* res,
                      Eigen::MatrixXd* jac) {
    double cost = 0;
    if (jtj) jtj->setZero();
    if (jtr) jtr->setZero();
    for (size_t k = 0; k < n; ++k) {
      const Eigen::Vector3d p = pose * X[k];
      if (!(p.z() > 1e-9)) return std::numeric_limits<double>::infinity();
      Eigen::Matrix<double, 2, 6> j;
      Eigen::Vector2d pix;
      point_jacobian(cam, kud, p, j, pix);
      // p = Exp(δr)·(R·X) + t + δt: ∂p/∂δt = I, ∂p/∂δr = −[R·X]×.
      j.rightCols<3>() = -j.leftCols<3>() * skew(Eigen::Vector3d(pose.linear() * X[k]));
      const Eigen::Vector2d r = pix - uv[k];
      cost += r.squaredNorm();
      if (jtj) *jtj += j.transpose() * j;
      if (jtr) *jtr += j.transpose() * r;
      if (res) res->segment<2>(2 * k) = r;
      if (jac) jac->block<2, 6>(2 * k, 0) = j;
    }
    return cost;
  };
  double lambda = 1e-6;
  Eigen::Matrix<double, 6, 6> jtj;
  Eigen::Matrix<double, 6, 1> jtr;
  double cost = evaluate(T, &jtj, &jtr, nullptr, nullptr);
  for (int it = 0; it < max_iterations && std::isfinite(cost); ++it) {
    Eigen::Matrix<double, 6, 6> a = jtj;
    a.diagonal() *= 1.0 + lambda;
    const Eigen::Matrix<double, 6, 1> delta = -a.ldlt().solve(jtr);
    Rigid3d next = T;
    next.linear() = exp_so3(delta.tail<3>()) * T.linear();
    next.translation() = T.translation() + delta.head<3>();
    Eigen::Matrix<double, 6, 6> jtj_n;
    Eigen::Matrix<double, 6, 1> jtr_n;
    const double cost_n = evaluate(next, &jtj_n, &jtr_n, nullptr, nullptr);
    if (cost_n < cost) {
      const bool converged = cost - cost_n < 1e-12 * (1 + cost) && delta.norm() < 1e-10;
      T = next;
      cost = cost_n;
      jtj = jtj_n;
      jtr = jtr_n;
      lambda = std::max(1e-9, lambda * 0.1);
      if (converged || delta.norm() < 1e-12) break;
    } else {
      lambda *= 10;
      if (lambda > 1e8) break;
    }
  }
  if (residuals) residuals->resize(2 * n);
  if (jacobian) jacobian->resize(2 * n, 6);
  if (residuals || jacobian) evaluate(T, nullptr, nullptr, residuals, jacobian);
  return T;
}

Rigid3d initial_pose(const vpCameraParameters& cam, const std::vector<Eigen::Vector3d>& X,
                     const std::vector<Eigen::Vector2d>& uv) {
  if (X.size() < 4 || X.size() != uv.size())
    throw InvalidArgument("initial_pose: need >= 4 matching points");
  std::vector<cv::Point3d> obj;
  std::vector<cv::Point2d> img;
  for (size_t k = 0; k < X.size(); ++k) {
    obj.emplace_back(X[k].x(), X[k].y(), X[k].z());
    const Eigen::Vector2d xy = normalise_px(cam, uv[k]);
    img.emplace_back(xy.x(), xy.y());
  }
  const cv::Mat k = cv::Mat::eye(3, 3, CV_64F);
  std::vector<cv::Mat> rvecs, tvecs;
  try {
    cv::solvePnPGeneric(obj, img, k, cv::noArray(), rvecs, tvecs, false, cv::SOLVEPNP_IPPE);
  } catch (const cv::Exception& e) {
    throw NotVisibleError(std::string("initial pose failed: ") + e.what());
  }
  if (rvecs.empty()) throw NotVisibleError("initial pose failed: degenerate dot configuration");
  cv::Mat r;
  cv::Rodrigues(rvecs[0], r);
  Rigid3d out = Rigid3d::Identity();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) out.linear()(i, j) = r.at<double>(i, j);
    out.translation()(i) = tvecs[0].at<double>(i);
  }
  return out;
}

TargetObservation estimate_dot_pose(const vpCameraParameters& cam, const DotTarget& target,
                                    const std::vector<int>& dot_index_in,
                                    const std::vector<Eigen::Vector2d>& centroids_in,
                                    const PoseOptions& opt, const std::optional<Rigid3d>& initial) {
  opt.Check();
  if (dot_index_in.size() != centroids_in.size())
    throw InvalidArgument("estimate_dot_pose: dot_index and centroids differ in size");
  std::vector<int> idx = dot_index_in;
  std::vector<Eigen::Vector2d> cen = centroids_in;
  std::vector<int> rejected;
  if (opt.method == PoseOptions::Method::kCornerP4P) {
    const int corners[4] = {target.index(0, 0), target.index(0, target.cols - 1),
                            target.index(target.rows - 1, 0),
                            target.index(target.rows - 1, target.cols - 1)};
    std::vector<int> i4;
    std::vector<Eigen::Vector2d> c4;
    for (int c : corners) {
      const auto it = std::find(idx.begin(), idx.end(), c);
      if (it == idx.end())
        throw NotVisibleError("P4P: corner dot " + std::to_string(c) + " not seen");
      i4.push_back(c);
      c4.push_back(cen[it - idx.begin()]);
    }
    idx = i4;
    cen = c4;
  }
  const int min_dots = opt.method == PoseOptions::Method::kCornerP4P ? 4 : opt.min_dots;
  if (static_cast<int>(idx.size()) < min_dots)
    throw NotVisibleError("target pose: " + std::to_string(idx.size()) + " dots seen, need " +
                          std::to_string(min_dots));
  const auto all_points = target.dots_in_target();
  std::vector<Eigen::Vector3d> X;
  for (int i : idx) {
    if (i < 0 || i >= target.num_dots()) throw InvalidArgument("estimate_dot_pose: bad dot index");
    X.push_back(all_points[i]);
  }
  Rigid3d T = initial ? *initial : initial_pose(cam, X, cen);
  std::vector<Eigen::Vector2d> corrected = cen;
  Eigen::VectorXd res;
  Eigen::MatrixXd jac;
  auto solve = [&]() {
    T = refine_pose(cam, X, corrected, T, opt.max_iterations);
    for (int b = 0; b < (opt.bias_correction ? opt.bias_iterations : 0); ++b) {
      for (size_t k = 0; k < X.size(); ++k) {
        const int r = idx[k] / target.cols, c = idx[k] % target.cols;
        corrected[k] = cen[k] - centroid_bias_px(cam, T, X[k], 0.5 * target.diameter_m(r, c));
      }
      T = refine_pose(cam, X, corrected, T, opt.max_iterations);
    }
    T = refine_pose(cam, X, corrected, T, opt.max_iterations, &res, &jac);
  };
  solve();
  // Outliers: drop the worst dot while it exceeds max(min_px, k·robust σ); refit each time.
  while (opt.method == PoseOptions::Method::kAllDots) {
    const size_t n = X.size();
    std::vector<double> e(n);
    for (size_t k = 0; k < n; ++k) e[k] = res.segment<2>(2 * k).norm();
    std::vector<double> sorted = e;
    std::nth_element(sorted.begin(), sorted.begin() + n / 2, sorted.end());
    // For 2-D Gaussian residuals of per-axis σ, the median norm is σ·√(2 ln 2) ≈ 1.177σ.
    const double sigma_robust = sorted[n / 2] / 1.1774;
    const double limit = std::max(opt.outlier_min_px, opt.outlier_sigmas * sigma_robust);
    const size_t worst = std::max_element(e.begin(), e.end()) - e.begin();
    if (e[worst] <= limit) break;
    if (static_cast<int>(n) - 1 < opt.min_dots)
      throw NotVisibleError("target pose: too many outlier dots (" +
                            std::to_string(rejected.size() + 1) + "), fewer than " +
                            std::to_string(opt.min_dots) + " consistent dots");
    rejected.push_back(idx[worst]);
    idx.erase(idx.begin() + worst);
    X.erase(X.begin() + worst);
    cen.erase(cen.begin() + worst);
    corrected.erase(corrected.begin() + worst);
    solve();
  }
  TargetObservation obs;
  obs.dot_index = idx;
  obs.centroids_px = cen;
  obs.centres_px = corrected;
  obs.rejected_index = rejected;
  obs.cam_from_target = T;
  obs.dots_used = static_cast<int>(idx.size());
  const double n2 = static_cast<double>(res.size());
  obs.reprojection_rms_px = std::sqrt(res.squaredNorm() / std::max(1.0, 0.5 * n2));
  const double dof = n2 - 6.0;
  obs.sigma_px =
      opt.sigma_px > 0 ? opt.sigma_px : (dof > 0 ? std::sqrt(res.squaredNorm() / dof) : 0.0);
  const Matrix6d jtj = jac.transpose() * jac;
  obs.pose_covariance = obs.sigma_px * obs.sigma_px * jtj.inverse();
  return obs;
}

}  // namespace omni::vision
