// A planar grid of dark circles on a light board, without an orientation cue: OpenCV's and ViSP's
// calibration targets (ViSP's grid2d.pdf photographed in visp-images-data's grid36-*.pgm is a
// symmetric 6×6 grid). docs/calibration.md "Boards".
//
// Board frame B: origin at the centre of circle (0, 0), x along increasing column, y along
// increasing row, z = x × y (into the board). Symmetric: circle (i = row, j = col) at
// (j·pitch, i·pitch, 0). Asymmetric (OpenCV's layout, cv::CALIB_CB_ASYMMETRIC_GRID with pattern
// size (cols, rows)): circle (i, j) at ((2j + i mod 2)·pitch, i·pitch, 0): rows are `pitch`
// apart, the circles of one row 2·pitch apart, every other row shifted by one pitch. Order:
// row-major (index i·cols + j), cv::findCirclesGrid's order.
//
// Centres: cv::findCirclesGrid finds and orders the grid; each centre is then the project's own
// (centre_refine.hpp: the area centroid of the dot's image, plane background, no threshold), and
// the calibration corrects the centroid's perspective bias with the current camera model
// (circle_bias.hpp; core/calibration/intrinsics.hpp). Units: metres.
#pragma once

#include <visp3/core/vpImage.h>

#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

namespace omni::vision {

struct CircleGrid {
  enum class Layout { kSymmetric, kAsymmetric };
  Layout layout = Layout::kSymmetric;
  int rows = 6;
  int cols = 6;
  double pitch_m = 0.03;
  double diameter_m = 0.02;

  int num_circles() const { return rows * cols; }
  /// Distance between neighbouring centres: pitch (symmetric) or √2·pitch (asymmetric) [m].
  double neighbour_distance_m() const;
  /// Centre of circle (i, j) in B [m].
  Eigen::Vector3d centre_in_board(int i, int j) const;
  /// All centres in B, row-major.
  std::vector<Eigen::Vector3d> centres_in_board() const;
};

/// The grid's centres in the image, row-major, with their area centroid refined at full
/// resolution (not yet corrected for perspective bias), and how: from the dots' edge band, as
/// wide as the image's measured blur needs, or, for a dot whose window cannot hold that band,
/// from the window's centroid (docs/vision.md "Detection" step 3).
struct CircleGridCentres {
  std::vector<Eigen::Vector2d> centres_px;
  /// Largest distance between OpenCV's blob centre and the refined centre [px] (a diagnostic).
  double max_refine_shift_px = 0;
  /// The blurred edge's σ, the median over the dots (blur and pixel footprint) [px]; NaN when
  /// fewer than half the dots could be measured (then the window's centroid).
  double edge_sigma_px = std::numeric_limits<double>::quiet_NaN();
  /// The blur alone, √(edge_sigma_px² − 1/12) [px]; NaN likewise.
  double edge_blur_px = std::numeric_limits<double>::quiet_NaN();
  /// The edge band's half-width the centres were taken from [px]; 0: the window's centroid.
  double edge_band_px = 0;
  /// How many dots took the window's centroid instead, their window (or the image's border)
  /// not holding the band (all of them when the blur was not measured).
  size_t window_centroid_dots = 0;
  /// "edge sigma 0.67 px (blur 0.60 px): edge band 1.50 px", or "...: window centroid (...)".
  std::string centre_method() const;
};

struct CircleGridOptions {
  /// < 0 (the default): the edge band follows the image's measured blur; 0: the window's
  /// centroid; > 0: a band of this half-width whatever the blur (the ellipse the moments' less the
  /// pixel's footprint only, as before the blur was measured: a comparison).
  double edge_band_px = -1;
};

/// Finds `grid` in `image`. Throws NotVisibleError naming what failed (the grid not found by
/// cv::findCirclesGrid, or a circle whose centre cannot be refined), InvalidArgument for an
/// empty image or an edge band wider than the refinement's margin.
CircleGridCentres detect_circle_grid(const vpImage<unsigned char>& image, const CircleGrid& grid,
                                     const CircleGridOptions& options = {});

}  // namespace omni::vision
