// Calibration boards in the project's JSON files: the "board" block of a rig file (a checkerboard,
// docs/formats.md "rig") and the board file ("omnimeter.board" version 1, docs/formats.md
// "board"): a checkerboard, a symmetric circle grid, an asymmetric circle grid (OpenCV's layout)
// or the omnimeter dot target (a target file, named by the board file). One reader for both.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/io/json_file.hpp"
#include "core/vision/checkerboard.hpp"
#include "core/vision/circle_grid.hpp"
#include "core/vision/target.hpp"

namespace omni::vision {

/// Reads the checkerboard at `node` (whose path is `where`, e.g. "board"; "" for the document's
/// root). FormatError naming the file and "where.field" for a missing or non-numeric field, fewer
/// than 2 inner corners a side, a non-positive square or a negative margin.
Checkerboard board_from_json(const io::JsonFile& file, const nlohmann::json& node,
                             const std::string& where);

/// {"inner_cols", "inner_rows", "square_m", "margin_m"}.
nlohmann::json board_to_json(const Checkerboard& board);

/// What a board file describes: a checkerboard, a circle grid or the dot target.
struct CalibrationBoard {
  enum class Kind { kCheckerboard, kCircleGrid, kDotTarget };
  std::string name;
  Kind kind = Kind::kCheckerboard;
  Checkerboard checkerboard;  ///< kCheckerboard
  CircleGrid circles;         ///< kCircleGrid
  DotTarget target;           ///< kDotTarget: the target file's layout
  /// kDotTarget: the "target" key as written (relative to the board file's folder, or absolute)
  /// and the path it was read from.
  std::string target_file, target_path;
  /// The calibration points in the board frame, in the detector's order: inner corners
  /// (checkerboard.hpp) or circle centres (circle_grid.hpp) [m]; the dot target: every dot's
  /// centre in W, row-major (the detector finds a subset, labelled by dot index).
  std::vector<Eigen::Vector3d> points_in_board() const;
  /// One line for messages: "checkerboard 9x6 inner corners, 25 mm squares".
  std::string describe() const;
  /// The "type" key of the file: "checkerboard", "circles_symmetric", "circles_asymmetric",
  /// "dot_target".
  std::string type_name() const;
};

/// Reads a board file ("omnimeter.board" version 1). FormatError naming the file and the field:
/// unknown "type", missing or non-numeric sizes, fewer than 2 rows/cols (asymmetric: 3 rows),
/// non-positive pitch or diameter, circles that touch (diameter ≥ the nearest-neighbour distance);
/// a dot target whose "target" is empty or names no file (the path looked for is said), or the
/// target file's own FormatError (naming the target file and its field).
CalibrationBoard load_board(const std::string& path);

/// The file's JSON (format, version, name, type and the sizes, or the dot target's "target" as
/// written); load_board reads it back exactly (a dot target's from the same folder).
nlohmann::json board_file_json(const CalibrationBoard& board);

}  // namespace omni::vision
