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
// weights, so their noise drops out: half the centre noise at 2 grey). The blurred edge's width is
// measured on every dot (`edge_sigma_px`, from the profile across the ellipse), so that a caller
// can give the band the width the image's blur needs (edge_band_for_blur, edge_band_centre; the
// circle grids' detection). Pixel coordinates: u = column, v = row, integer at pixel centres.
#pragma once

#include <visp3/core/vpImage.h>

#include <Eigen/Core>
#include <limits>
#include <vector>

namespace omni::vision {

/// The narrowest edge band of circle-grid intrinsics calibration (detect_circle_grid): half the
/// window centroid's noise at 0.6 px of blur (docs/vision.md "Detection" step 3). Not the main
/// path's default: on a random rig with 1.07 px of blur it made the measured points
/// overconfident (docs/accuracy.md "Random rigs").
constexpr double kCircleGridEdgeBandPx = 1.5;
/// The band's half-width in units of the edge's σ (blur with the pixel's footprint): an erf edge
/// has 2Φ(2) − 1 = 95.4 % of its transition within ±2σ (bands of 1.9σ and 2.25σ measured alike at
/// 0.6 px of blur, 1.5σ biased: docs/calibration.md "The band's width"). At 0.6 px of blur (σ
/// 0.67 px with the pixel) the band is kCircleGridEdgeBandPx; at 1.0 px (σ 1.04 px) 2.08 px, at
/// 1.5 px 3.06 px (edge_band_reach_px: what a dot's window holds).
constexpr double kEdgeBandSigmas = 2.0;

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
  /// centroid. At most `margin_px` (circle-grid calibration takes the band from the measured
  /// blur instead: edge_band_for_blur, edge_band_centre).
  double edge_band_px = 0;
  /// Measure the blurred edge's σ (RefinedDot::edge_sigma_px; one more pass over the dot's edge,
  /// within `margin_px` of its ellipse). Off: NaN.
  bool measure_edge = false;
  /// Throws InvalidArgument naming the bad field.
  void check() const;
};

struct RefinedDot {
  Eigen::Vector2d centre_px{0, 0};
  Eigen::Matrix2d cov_px2 = Eigen::Matrix2d::Identity();  ///< second moments of the dark area
  double area_px = 0;                                     ///< Σw: dark area [px²]
  double contrast = 0;                                    ///< background − dark [grey]
  double background_rms = 0;  ///< rms of the ring about its plane [grey]: the noise σ estimate
  /// σ of the blurred edge across the dot's ellipse, the blur and the pixel's footprint together
  /// (σ² = σ_blur² + 1/12 px² for a sensor that integrates over its pixels) [px], from the
  /// normalised profile within `margin_px` of the ellipse; NaN if it could not be measured.
  double edge_sigma_px = std::numeric_limits<double>::quiet_NaN();
  bool ok = false;  ///< false: window left the image, no contrast, or degenerate moments
  // What edge_band_centre needs to take the centre again from another band, without refitting.
  Eigen::Vector2d window_centre_px{0, 0};  ///< the window's centroid (before any band)
  Eigen::Vector3d plane{0, 0, 0};  ///< background bg₀ + a·(u − u_c) + b·(v − v_c) about plane_at
  Eigen::Vector2d plane_at_px{0, 0};
  double dark = 0;  ///< the core's mean [grey]
};

/// A dot's seed: its centre and second moments [px, px²].
struct DotSeed {
  Eigen::Vector2d centre_px{0, 0};
  Eigen::Matrix2d cov_px2 = Eigen::Matrix2d::Identity();
};

/// Refines a dot seeded at `centre_px` with shape `cov_px2` (second moments of the dot, px²).
/// `neighbours`: the other dots of the image, whose windows (inner_scale × their ellipse +
/// margin_px: the dot and its blurred edge) are left out of this dot's background ring, so that
/// a neighbour's edge neither tilts the plane (which pulls a grid's outer dots outwards) nor
/// shares its pixel noise with this centre (docs/vision.md "Detection" step 3). A seed whose
/// centre lies inside this dot's own ellipse is taken for the dot itself and ignored, so the
/// whole image's list may be given. InvalidArgument for invalid options.
RefinedDot refine_dot(const vpImage<unsigned char>& image, const Eigen::Vector2d& centre_px,
                      const Eigen::Matrix2d& cov_px2, const RefineOptions& options = {},
                      const std::vector<DotSeed>& neighbours = {});

/// The centre of a dot refined by refine_dot (on the same image) from its edge band of half-width
/// `band_px` about the dot's ellipse, its moments less the edge's σ² (`edge_sigma_px`, so that the
/// band is centred on the edge: the blur widens the moments by σ²): the band's centroid, then the
/// centre of the blurred ellipse (an erf edge of that σ, its size free) fitted to the band's
/// pixels by least squares, which weighs each pixel by the edge's slope there (the band's
/// centroid where the fit fails, the window's centroid when the band is degenerate).
/// InvalidArgument unless 0 < band_px.
Eigen::Vector2d edge_band_centre(const vpImage<unsigned char>& image, const RefinedDot& dot,
                                 double band_px, double edge_sigma_px);

/// The widest edge band a refined dot's window holds, within the image: margin_px +
/// (inner_scale − 1)·ρ_min (the window reaches that far beyond the dot's ellipse along its minor
/// axis; the background ring begins further out), less what the image's border cuts [px].
double edge_band_reach_px(const vpImage<unsigned char>& image, const RefinedDot& dot,
                          const RefineOptions& options = {});

/// The edge band an edge of σ `edge_sigma_px` needs: max(min_band_px, kEdgeBandSigmas·σ) [px].
double edge_band_for_blur(double edge_sigma_px, double min_band_px = kCircleGridEdgeBandPx);

/// σ of the blur alone from the edge's σ: √(σ² − 1/12) (the pixel's footprint removed), 0 below.
double blur_of_edge_sigma(double edge_sigma_px);

}  // namespace omni::vision
