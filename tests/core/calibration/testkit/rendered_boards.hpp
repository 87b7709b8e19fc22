// Rendered calibration boards with known truth, shared by the intrinsics tests and
// bench_intrinsics (docs/calibration.md "Uncertainty of the intrinsics", "Circle grids against
// OpenCV and ViSP"): a random camera, random board poses that keep the board inside the image,
// and detections labelled by the nearest true image point.
#pragma once

#include <Eigen/Core>
#include <random>
#include <vector>

#include "core/camera/intrinsics.hpp"
#include "core/geometry/rigid.hpp"
#include "core/vision/circle_grid.hpp"
#include "core/vision/target.hpp"

namespace omni::testkit {

/// A plain grid of dark circles (no orientation cue), `rows`×`cols`, centres `pitch_m` apart.
DotTarget plain_circle_grid(int rows, int cols, double pitch_m, double diameter_m);

/// The circle grid the detector is given for a dot target (rows, cols, pitch, diameter).
vision::CircleGrid circle_grid_of(const DotTarget& target);

/// A VGA camera drawn at random: px ∈ [750, 850], py = px·[0.995, 1.005], u0 = 320 ± 10,
/// v0 = 240 ± 10, kud ∈ [−0.12, 0.04], kdu = 0 (four draws from `unit` in that order).
camera::Intrinsicsd random_vga_camera(std::mt19937_64& rng);

/// A board pose tilted by `tilt` [rad] about a random in-plane axis (and a spin of ±0.3 rad),
/// 0.42–0.54 m away, its `centre_in_board` placed at random in the middle of a width×height image
/// (±3/8 of the width, ±1/3 of the height), redrawn until every point of `outline` (board frame
/// [m]) is 12 px (VGA; scaled with the width) inside the image, at most 200 times.
Rigid3d draw_board_pose(std::mt19937_64& rng, const camera::Intrinsicsd& cam,
                        const std::vector<Eigen::Vector3d>& outline,
                        const Eigen::Vector3d& centre_in_board, double tilt, unsigned width,
                        unsigned height);

/// For each detected pixel in `found`, the index of the nearest of `truth_px`.
std::vector<size_t> nearest_labels(const std::vector<Eigen::Vector2d>& found,
                                   const std::vector<Eigen::Vector2d>& truth_px);

}  // namespace omni::testkit
