// The target file ("omnimeter.target" version 1): reading, writing, validating a DotTarget.
// Format: docs/vision.md ("Target file"); default share/targets/paper-7x7.json.
//
//   { "format": "omnimeter.target", "version": 1, "name": "paper-7x7",
//     "rows": 7, "cols": 7, "pitch_m": 0.015, "dot_diameter_m": 0.006,
//     "cue": { "dot_diameter_m": 0.009, "dots": [[0,0],[0,1],[1,0],[0,2]] },   // [row, col]
//     "margin_m": 0.015, "reference_point_m": [0, 0, 0] }                        // in W [m]
#pragma once

#include <string>

#include "core/vision/target.hpp"

namespace omni::vision {

/// Reads and validates a target file. Throws FormatError(path, field, what) naming the field.
DotTarget load_target(const std::string& path);

/// Writes `target` atomically (validates first: InvalidArgument if it is not a valid target).
void save_target(const std::string& path, const DotTarget& target);

/// Throws InvalidArgument naming what is wrong: rows/cols < 2, non-positive sizes, dots that
/// touch (diameter ≥ pitch/2 for the cue, so each dot stays inside its own lattice cell), cue
/// dots outside the grid or repeated, cue not at least 1.3× the normal dot, or a cue set that
/// some rotation or mirror of the grid maps onto itself (the four rotations would not be told
/// apart, or a mirrored view would not be refused).
void validate_target(const DotTarget& target);

}  // namespace omni::vision
