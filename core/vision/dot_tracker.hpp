// Frame-to-frame tracking of the dot target. docs/vision.md ("Tracking").
//
// With a previous pose, every dot's image (centre and ellipse shape, from the pose and the local
// Jacobian of the projection) is predicted; each dot is followed by a ViSP vpDot2 seeded at the
// prediction (or, with use_vpdot2 = false, refined directly from the prediction), refined to
// sub-pixel (centre_refine.hpp), and the pose re-estimated from the previous one. If too few dots
// follow, or the residuals grow, the tracker falls back to a cold detection (dot_detector.hpp)
// in the same call. No state survives an exception: a failed frame leaves the tracker reset.
#pragma once

#include <visp3/blob/vpDot2.h>
#include <visp3/core/vpCameraParameters.h>
#include <visp3/core/vpImage.h>

#include <optional>
#include <vector>

#include "core/vision/dot_detector.hpp"

namespace omni::vision {

struct TrackOptions {
  DetectOptions detect;
  bool use_vpdot2 = true;          ///< follow dots with vpDot2 before refinement
  double max_rms_px = 0.5;         ///< tracked pose rms above this: fall back to detection
  double min_dot_fraction = 0.5;   ///< fewer dots than this × the last frame's: fall back
  double max_jump_fraction = 0.4;  ///< a dot may move at most this × pitch in pixels
  /// Bias-correction rounds when tracking: the previous pose is already close, so one round
  /// (correction from the previous pose, then the pose) is as good as the cold path's three.
  int track_bias_iterations = 1;
};

class DotTracker {
 public:
  DotTracker(const vpCameraParameters& cam, const DotTarget& target, TrackOptions options = {});

  /// Tracks (or detects, on the first frame and after a loss). Throws NotVisibleError if
  /// neither finds the target (the tracker is then reset).
  TargetObservation process(const vpImage<unsigned char>& image);
  void reset();
  bool tracking() const { return last_.has_value(); }

 private:
  std::optional<TargetObservation> track(const vpImage<unsigned char>& image);

  vpCameraParameters cam_;
  DotTarget target_;
  TrackOptions opt_;
  std::optional<TargetObservation> last_;
  std::vector<vpDot2> dots_;
  std::vector<bool> dot_live_;
};

/// Predicted area centroid [px] and second moments [px²] of dot `index` under `cam_from_target`.
void predict_dot(const vpCameraParameters& cam, const DotTarget& target,
                 const Rigid3d& cam_from_target, int index, Eigen::Vector2d& centroid_px,
                 Eigen::Matrix2d& cov_px2);

}  // namespace omni::vision
