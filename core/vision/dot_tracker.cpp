// Frame-to-frame dot tracking (see dot_tracker.hpp).
#include "core/vision/dot_tracker.hpp"

#include <visp3/core/vpException.h>

#include <Eigen/Eigenvalues>

#include <cmath>

#include "core/common/error.hpp"
#include "core/vision/circle_bias.hpp"

namespace omni::vision {

void predict_dot(const vpCameraParameters& cam, const DotTarget& t, const Rigid3d& T, int index,
                 Eigen::Vector2d& centroid, Eigen::Matrix2d& cov) {
  const int r = index / t.cols, c = index % t.cols;
  const Eigen::Vector3d q = t.dot_in_target(r, c);
  const double rho = 0.5 * t.diameter_m(r, c);
  const Eigen::Vector3d p = T * q;
  const Eigen::Vector2d uv = project_px(cam, p);
  centroid = uv + centroid_bias_px(cam, T, q, rho, 16);
  // Local Jacobian of plane coordinates → pixels, by central differences over the dot radius.
  Eigen::Matrix2d j;
  for (int k = 0; k < 2; ++k) {
    const Eigen::Vector3d d = rho * T.linear().col(k);
    j.col(k) = (project_px(cam, p + d) - project_px(cam, p - d)) / (2 * rho);
  }
  cov = j * (0.25 * rho * rho) * j.transpose();
}

DotTracker::DotTracker(const vpCameraParameters& cam, const DotTarget& target, TrackOptions options)
    : cam_(cam),
      target_(target),
      opt_(std::move(options)),
      dots_(target.num_dots()),
      dot_live_(target.num_dots(), false) {}

void DotTracker::reset() {
  last_.reset();
  std::fill(dot_live_.begin(), dot_live_.end(), false);
}

std::optional<TargetObservation> DotTracker::track(const vpImage<unsigned char>& image) {
  const Rigid3d& prev = last_->cam_from_target;
  const int w = static_cast<int>(image.getWidth()), h = static_cast<int>(image.getHeight());
  std::vector<int> idx;
  std::vector<Eigen::Vector2d> cen;
  for (int k = 0; k < target_.num_dots(); ++k) {
    Eigen::Vector2d pred;
    Eigen::Matrix2d cov;
    predict_dot(cam_, target_, prev, k, pred, cov);
    const double reach = 4.5 * std::sqrt(cov.eigenvalues().real().maxCoeff()) + 4;
    if (pred.x() < reach || pred.y() < reach || pred.x() > w - reach || pred.y() > h - reach) {
      dot_live_[k] = false;
      continue;
    }
    // Pitch in pixels near this dot: the jump limit.
    const double pitch_px = 2.0 * std::sqrt(cov.eigenvalues().real().minCoeff()) /
                            (0.5 * target_.diameter_m(k / target_.cols, k % target_.cols)) *
                            target_.pitch_m;
    Eigen::Vector2d seed = pred;
    if (opt_.use_vpdot2) {
      try {
        vpDot2& d = dots_[k];
        if (!dot_live_[k]) {
          d = vpDot2();
          d.setGraphics(false);
          d.setComputeMoments(false);
          d.setGrayLevelPrecision(0.7);
          d.setEllipsoidShapePrecision(0.5);
          d.initTracking(image, vpImagePoint(pred.y(), pred.x()));
        } else {
          d.track(image);
        }
        const vpImagePoint cog = d.getCog();
        seed = {cog.get_u(), cog.get_v()};
        dot_live_[k] = true;
      } catch (const vpException&) {
        dot_live_[k] = false;
        continue;
      }
      if ((seed - pred).norm() > opt_.max_jump_fraction * pitch_px) {
        dot_live_[k] = false;
        continue;
      }
    }
    const RefinedDot rd = refine_dot(image, seed, cov, opt_.detect.refine);
    if (!rd.ok || (rd.centre_px - pred).norm() > opt_.max_jump_fraction * pitch_px) {
      dot_live_[k] = false;
      continue;
    }
    idx.push_back(k);
    cen.push_back(rd.centre_px);
  }
  if (static_cast<double>(idx.size()) < opt_.min_dot_fraction * last_->dots_used ||
      static_cast<int>(idx.size()) < opt_.detect.pose.min_dots)
    return std::nullopt;
  try {
    PoseOptions po = opt_.detect.pose;
    po.bias_iterations = opt_.track_bias_iterations;
    TargetObservation obs = estimate_dot_pose(cam_, target_, idx, cen, po, prev);
    if (obs.reprojection_rms_px > opt_.max_rms_px) return std::nullopt;
    obs.tracked = true;
    return obs;
  } catch (const NotVisibleError&) {
    return std::nullopt;
  }
}

TargetObservation DotTracker::process(const vpImage<unsigned char>& image) {
  if (last_) {
    auto obs = track(image);
    if (obs) {
      last_ = obs;
      return *obs;
    }
    reset();
  }
  try {
    TargetObservation obs = detect_dot_target(image, cam_, target_, opt_.detect);
    last_ = obs;
    return obs;
  } catch (...) {
    reset();
    throw;
  }
}

}  // namespace omni::vision
