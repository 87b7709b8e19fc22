// Rendering planar objects (dot targets, checkerboards, flat patches) through a distorted camera.
// docs/vision.md ("Renderer").
//
// Method: analytic anti-aliasing, not texture sampling. For every pixel inside an object's
// projected bounding box the pixel centre is carried back through the exact inverse of the camera
// model (core/camera/intrinsics.hpp: u = u0 + px·x·(1 + kud·r²), inverted by Newton iterations, so
// rendering and `true_dot_centres` use one and the same camera) onto the object's plane; the local
// 2×2 Jacobian of that map turns the signed distance to the nearest pattern edge into a pixel-space
// half-plane, and the pixel's coverage is that half-plane seen through the unit pixel square and
// the Gaussian defocus blur together, in closed form (the blur acts on the scene before the pixels
// integrate it, as a lens's does; a dot's rim is taken with its curvature to first order; where one
// object's blurred edge overlaps another's, the sharp composite is averaged over the blur by
// Gauss–Hermite quadrature). Then illumination gradient (multiplicative), Gaussian sensor noise
// over the whole image (table-driven, from a xoshiro256** stream seeded by `seed`), rounding to
// 8 bits.
//
// Conventions: pixel (u = column, v = row) integer coordinates are pixel centres (ViSP, OpenCV);
// frames: `cam_from_object` maps object-frame points [m] to the camera frame (x right, y down,
// z forward). Objects are painted in list order: a later object covers an earlier one.
// Failure: InvalidArgument for a zero-size image, a non-positive focal length, or invalid formation
// values (negative sigma, grey levels outside 0..255). An object behind the camera or out of view
// is skipped (nothing drawn); pixels beyond the model's monotonic radius (the image of no ray)
// show the background. Deterministic: same inputs and seed give the same bytes.
#pragma once

#include <visp3/core/vpImage.h>
#include <visp3/core/vpImagePoint.h>

#include <cstdint>
#include <variant>
#include <vector>

#include "core/camera/intrinsics.hpp"
#include "core/geometry/rigid.hpp"
#include "core/vision/checkerboard.hpp"
#include "core/vision/target.hpp"

namespace omni::sim {

/// A uniform rectangle, e.g. an occluder or a stray reflection. Object frame: centred on the
/// origin, sides along x and y. `grey` is its grey level before illumination (0..255).
struct FlatPatch {
  double width_m = 0.02;
  double height_m = 0.02;
  int grey = 25;
  /// If true the patch is an ellipse inscribed in the rectangle (a stray blob), else a rectangle.
  bool elliptic = false;
};

struct PlanarObject {
  Rigid3d cam_from_object = Rigid3d::Identity();
  std::variant<DotTarget, Checkerboard, FlatPatch> pattern;
};

struct ImageFormation {
  double blur_sigma_px = 0.6;     ///< Gaussian defocus blur; 0 disables it
  double noise_sigma_grey = 2.0;  ///< additive Gaussian sensor noise [grey levels]; 0 disables it
  double gradient = 0.15;  ///< fractional illumination change corner (0,0) to corner (w−1,h−1)
  int black = 25;          ///< printed black [grey]
  int white = 225;         ///< printed white (board) [grey]
  int background = 110;    ///< the scene behind the objects [grey]
  /// Throws InvalidArgument naming the bad field.
  void check() const;
};

/// Renders `objects` into a width×height 8-bit image. See the file comment for the method.
vpImage<unsigned char> render(const camera::Intrinsicsd& cam, unsigned width, unsigned height,
                              const std::vector<PlanarObject>& objects,
                              const ImageFormation& formation, uint64_t seed);

/// Exact image [px] of each dot centre of `target` (row-major, index r·cols + c), through the
/// camera model. Not the centroid of the projected ellipse: that is biased under perspective
/// (docs/vision.md "Perspective bias").
/// vpImagePoint is (i = row = v, j = column = u).
std::vector<vpImagePoint> true_dot_centres(const camera::Intrinsicsd& cam,
                                           const Rigid3d& cam_from_target, const DotTarget& target);

/// The camera model's pixel of a point in the camera frame [m] as a vpImagePoint; throws
/// InvalidArgument unless z > 0.
vpImagePoint project_point(const camera::Intrinsicsd& cam, const Eigen::Vector3d& p_in_cam);

}  // namespace omni::sim
