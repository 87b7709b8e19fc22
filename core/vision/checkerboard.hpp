// A planar checkerboard (calibration board, the seed's outside-in board).
//
// Board frame B: origin at the first inner corner (row 0, column 0); x along increasing column,
// y along increasing row, z = x × y (into the board). Inner corner (i = row, j = col) is at
// (j·square_m, i·square_m, 0). The printed squares run from (−square_m, −square_m) to
// (inner_cols·square_m, inner_rows·square_m); the square whose lower corner is (−square_m,
// −square_m) is black, colours alternate; a white border of `margin_m` surrounds the squares.
// Units: metres.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace omni {

struct Checkerboard {
  int inner_cols = 9;
  int inner_rows = 6;
  double square_m = 0.025;
  double margin_m = 0.03;

  int num_corners() const { return inner_cols * inner_rows; }
  /// Inner corner (i, j) in B [m].
  Eigen::Vector3d corner_in_board(int i, int j) const { return {j * square_m, i * square_m, 0.0}; }
  /// All inner corners in B, row-major (index i·inner_cols + j), OpenCV's order for an unrotated
  /// view.
  std::vector<Eigen::Vector3d> corners_in_board() const {
    std::vector<Eigen::Vector3d> out;
    out.reserve(num_corners());
    for (int i = 0; i < inner_rows; ++i)
      for (int j = 0; j < inner_cols; ++j) out.push_back(corner_in_board(i, j));
    return out;
  }
};

}  // namespace omni
