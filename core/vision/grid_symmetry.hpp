// The eight symmetries of a square lattice (the dihedral group D4) and the cue's role in telling
// them apart. Lattice points are written (x, y) = (column, row).
//
// An image of the target gives lattice coordinates up to one of these eight maps. A front view
// (camera looking at the printed face) is a rotation (det +1): the image basis is right-handed in
// (u right, v down) exactly as the target's (x along columns, y along rows). A mirrored view
// (seen through the board, or in a mirror) is a reflection (det −1) and is refused.
#pragma once

#include <array>
#include <optional>
#include <utility>
#include <vector>

#include "core/vision/target.hpp"

namespace omni::vision {

/// An integer 2×2 matrix {{a, b}, {c, d}} with det ±1 (unimodular): (x, y) ↦ (a·x + b·y, c·x +
/// d·y). The D4 elements are the orthogonal ones; an image lattice's reduced basis may differ from
/// the target's axes by any unimodular map (a shear at strong obliquity along a diagonal).
struct LatticeMap {
  int a, b, c, d;
  int det() const { return a * d - b * c; }
  std::pair<int, int> apply(int x, int y) const { return {a * x + b * y, c * x + d * y}; }
  /// The inverse (exact for det ±1).
  LatticeMap inverse() const {
    const int s = det();
    return {s * d, -s * b, -s * c, s * a};
  }
};

/// The eight elements of D4; element 0 is the identity, 1..3 the rotations, 4..7 reflections.
const std::array<LatticeMap, 8>& d4();

/// True if some non-identity element of D4, followed by the translation that maps the grid's
/// bounding box onto itself, maps the cue set onto itself.
bool cue_is_symmetric(const DotTarget& target);

/// A match of observed cue lattice points to the target's cue: lattice = map·(col, row) + offset.
struct CueMatch {
  LatticeMap map;
  int offset_x, offset_y;
};

/// All unimodular affine maps (lattice = map·(col, row) + offset) that carry the target's cue set
/// exactly onto `observed_cue` (lattice (x, y) points). Empty if none: the cue is incomplete or
/// absent. A cue may admit more than one such map (the L cue also maps onto itself by a
/// shear-reflection); choose_cue_match picks among them with the whole lattice.
std::vector<CueMatch> match_cue(const DotTarget& target,
                                const std::vector<std::pair<int, int>>& observed_cue);

/// Of `matches`, the one that puts the most of `lattice_points` inside the target's grid.
/// Returns −1 if `matches` is empty or the best count is shared by maps that differ (ambiguous).
int choose_cue_match(const DotTarget& target, const std::vector<CueMatch>& matches,
                     const std::vector<std::pair<int, int>>& lattice_points);

}  // namespace omni::vision
