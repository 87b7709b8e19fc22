// Sub-pixel centre of a dark elliptic dot on a bright background, at full resolution.
// docs/vision.md ("Centre refinement").
//
// The dot's window is its moment ellipse scaled by `inner_scale` (plus the blur's reach); the
// background is a plane I_bg(u, v) fitted by least squares to a ring between `ring_inner` and
// `ring_outer` times the ellipse (so the illumination gradient across the window does not bias
// the centre), without the ring pixels far darker than the median residual (a robust scale: at
// strong foreshortening neighbours and the board's edge can fill much of the ring); the dark level
// is the mean of the core (within `core_scale`). Each window pixel weighs w = (I_bg − I)/(I_bg −
// I_dark), not clamped, so noise does not bias the sum. The centre is the w-weighted centroid (the
// area centroid of the dot's image: blur and the pixel footprint leave it unchanged), the area Σw;
// the window follows the centre for `iterations` rounds. The area and the second moments stay
// those of the window; with `edge_band_px` > 0 the centre is then the same area centroid from the
// dot's edge band only (the pixels deeper inside weigh 1, those further out 0, their expected
// weights, so their noise drops out: half the centre noise at 2 grey). Pixel coordinates:
// u = column, v = row, integer at pixel centres.
#pragma once

#include <visp3/core/vpImage.h>

#include <Eigen/Core>

namespace omni::vision {

/// The edge band of circle-grid intrinsics calibration (detect_circle_grid): half the window
/// centroid's noise at the blur it was measured at (docs/vision.md "Detection" step 3). Not the
/// main path's default: on a random rig with 1.07 px of blur it made the measured points
/// overconfident (docs/accuracy.md "Random rigs").
constexpr double kCircleGridEdgeBandPx = 1.5;

struct RefineOptions {
  double inner_scale = 1.2;    ///< window = this × the dot ellipse, + blur margin
  double margin_px = 2.2;      ///< added to the window radius (blur, edge pixels)
  double ring_inner = 1.5;     ///< background ring, inner edge (× ellipse), + margin
  double ring_outer = 1.9;     ///< background ring, outer edge (× ellipse), + margin
  double core_scale = 0.5;     ///< core for the dark level (× ellipse)
  int iterations = 3;          ///< window recentring rounds (stops early below 1e-3 px)
  double min_contrast = 20.0;  ///< background − dark below this [grey]: not a dot
  /// > 0: the centre is the centroid of the dot's edge band (this many px either side of the
  /// ellipse), the pixels beyond it weighing their expected 1 (inside) or 0 (outside); the band
  /// must hold the blurred edge (1.5 px: 2.2σ of 0.6 px blur with the pixel), or it cuts it and
  /// biases the centre. 0 (the default, the dot target's detection on every rig): the window's
  /// centroid. Circle-grid calibration uses kCircleGridEdgeBandPx. At most `margin_px`.
  double edge_band_px = 0;
  /// Throws InvalidArgument naming the bad field.
  void check() const;
};

struct RefinedDot {
  Eigen::Vector2d centre_px{0, 0};
  Eigen::Matrix2d cov_px2 = Eigen::Matrix2d::Identity();  ///< second moments of the dark area
  double area_px = 0;                                     ///< Σw: dark area [px²]
  double contrast = 0;                                    ///< background − dark [grey]
  double background_rms = 0;  ///< rms of the ring about its plane [grey]: the noise σ estimate
  bool ok = false;            ///< false: window left the image, no contrast, or degenerate moments
};

/// Refines a dot seeded at `centre_px` with shape `cov_px2` (second moments of the dot, px²).
/// InvalidArgument for invalid options.
RefinedDot refine_dot(const vpImage<unsigned char>& image, const Eigen::Vector2d& centre_px,
                      const Eigen::Matrix2d& cov_px2, const RefineOptions& options = {});

}  // namespace omni::vision
