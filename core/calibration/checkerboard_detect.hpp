// Checkerboard corners for calibration (OpenCV findChessboardCorners + cornerSubPix), ordered as
// Checkerboard::corners_in_board() (core/vision/checkerboard.hpp): the 180° ambiguity of a board
// with inner_cols ≠ inner_rows (and the 4-fold one of a square board) is resolved by the colour
// of the square beyond corner (0, 0), which is black on the printed board.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "core/vision/checkerboard.hpp"

namespace omni {

/// Corners of `board` in an 8-bit grey image of `width`×`height` pixels stored row-major in
/// `pixels`. Throws NotVisibleError if the board is not found whole, InvalidArgument for a null
/// or empty image.
std::vector<Eigen::Vector2d> detect_checkerboard(const unsigned char* pixels, unsigned width,
                                                 unsigned height, const Checkerboard& board);

}  // namespace omni
