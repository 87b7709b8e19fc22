#include "core/vision/board_file.hpp"

#include <cmath>
#include <filesystem>
#include <sstream>

#include "core/vision/target_file.hpp"

namespace omni::vision {
namespace {

std::string field(const std::string& where, const std::string& key) {
  return where.empty() ? key : where + "." + key;
}

std::string mm(double m) {
  std::ostringstream s;
  s << m * 1e3;
  return s.str();
}

}  // namespace

Checkerboard board_from_json(const io::JsonFile& f, const nlohmann::json& node,
                             const std::string& where) {
  Checkerboard b;
  b.inner_cols = f.integer(node, "inner_cols", where);
  b.inner_rows = f.integer(node, "inner_rows", where);
  if (b.inner_cols < 2) f.fail(field(where, "inner_cols"), "expected at least 2");
  if (b.inner_rows < 2) f.fail(field(where, "inner_rows"), "expected at least 2");
  b.square_m = f.number(node, "square_m", where);
  if (!(b.square_m > 0)) f.fail(field(where, "square_m"), "expected a positive square size");
  b.margin_m = f.number(node, "margin_m", where);
  if (b.margin_m < 0) f.fail(field(where, "margin_m"), "expected >= 0");
  return b;
}

nlohmann::json board_to_json(const Checkerboard& b) {
  return {{"inner_cols", b.inner_cols},
          {"inner_rows", b.inner_rows},
          {"square_m", b.square_m},
          {"margin_m", b.margin_m}};
}

std::vector<Eigen::Vector3d> CalibrationBoard::points_in_board() const {
  if (kind == Kind::kDotTarget) return target.dots_in_target();
  return kind == Kind::kCheckerboard ? checkerboard.corners_in_board() : circles.centres_in_board();
}

std::string CalibrationBoard::type_name() const {
  if (kind == Kind::kCheckerboard) return "checkerboard";
  if (kind == Kind::kDotTarget) return "dot_target";
  return circles.layout == CircleGrid::Layout::kSymmetric ? "circles_symmetric"
                                                          : "circles_asymmetric";
}

std::string CalibrationBoard::describe() const {
  if (kind == Kind::kCheckerboard) {
    return "checkerboard " + std::to_string(checkerboard.inner_cols) + "x" +
           std::to_string(checkerboard.inner_rows) + " inner corners, " +
           mm(checkerboard.square_m) + " mm squares";
  }
  if (kind == Kind::kDotTarget) {
    return "dot target " + target.name + " " + std::to_string(target.rows) + " rows x " +
           std::to_string(target.cols) + " cols, pitch " + mm(target.pitch_m) + " mm, dots " +
           mm(target.dot_diameter_m) + " mm (" + std::to_string(target.cue_dots.size()) +
           " cue dots of " + mm(target.cue_dot_diameter_m) + " mm not used)";
  }
  return std::string(circles.layout == CircleGrid::Layout::kSymmetric ? "symmetric"
                                                                      : "asymmetric") +
         " circle grid " + std::to_string(circles.rows) + " rows x " +
         std::to_string(circles.cols) + " cols, pitch " + mm(circles.pitch_m) + " mm, circles " +
         mm(circles.diameter_m) + " mm";
}

CalibrationBoard load_board(const std::string& path) {
  const io::JsonFile f = io::JsonFile::load(path, "omnimeter.board", 1);
  const nlohmann::json& root = f.root();
  CalibrationBoard b;
  b.name = f.string(root, "name");
  const std::string type = f.string(root, "type");
  if (type == "checkerboard") {
    b.kind = CalibrationBoard::Kind::kCheckerboard;
    b.checkerboard = board_from_json(f, root, "");
    return b;
  }
  if (type == "dot_target") {
    // The layout is the target file's (one description of the printed target, the one the
    // measuring faces read), found as a rig file finds its target: relative to this file.
    b.kind = CalibrationBoard::Kind::kDotTarget;
    b.target_file = f.string(root, "target");
    if (b.target_file.empty()) f.fail("target", "expected the name of a target file");
    std::filesystem::path p(b.target_file);
    if (p.is_relative()) p = std::filesystem::path(path).parent_path() / p;
    std::error_code ec;
    if (!std::filesystem::is_regular_file(p, ec)) {
      f.fail("target", "the target file " + p.string() + " does not exist");
    }
    b.target_path = p.string();
    b.target = load_target(b.target_path);
    return b;
  }
  if (type != "circles_symmetric" && type != "circles_asymmetric") {
    f.fail("type",
           "expected \"checkerboard\", \"circles_symmetric\", \"circles_asymmetric\" or "
           "\"dot_target\", got \"" +
               type + "\"");
  }
  b.kind = CalibrationBoard::Kind::kCircleGrid;
  CircleGrid& g = b.circles;
  g.layout = type == "circles_symmetric" ? CircleGrid::Layout::kSymmetric
                                         : CircleGrid::Layout::kAsymmetric;
  g.rows = f.integer(root, "rows");
  g.cols = f.integer(root, "cols");
  const int min_rows = g.layout == CircleGrid::Layout::kSymmetric ? 2 : 3;
  if (g.rows < min_rows) f.fail("rows", "expected at least " + std::to_string(min_rows));
  if (g.cols < 2) f.fail("cols", "expected at least 2");
  g.pitch_m = f.number(root, "pitch_m");
  if (!(g.pitch_m > 0)) f.fail("pitch_m", "expected a positive pitch");
  g.diameter_m = f.number(root, "diameter_m");
  if (!(g.diameter_m > 0)) f.fail("diameter_m", "expected a positive diameter");
  if (!(g.diameter_m < g.neighbour_distance_m())) {
    f.fail("diameter_m", "circles of " + mm(g.diameter_m) +
                             " mm touch at a neighbour distance of " +
                             mm(g.neighbour_distance_m()) + " mm");
  }
  return b;
}

nlohmann::json board_file_json(const CalibrationBoard& b) {
  nlohmann::json j = {
      {"format", "omnimeter.board"}, {"version", 1}, {"name", b.name}, {"type", b.type_name()}};
  if (b.kind == CalibrationBoard::Kind::kCheckerboard) {
    j.update(board_to_json(b.checkerboard));
  } else if (b.kind == CalibrationBoard::Kind::kDotTarget) {
    j["target"] = b.target_file;
  } else {
    j["rows"] = b.circles.rows;
    j["cols"] = b.circles.cols;
    j["pitch_m"] = b.circles.pitch_m;
    j["diameter_m"] = b.circles.diameter_m;
  }
  return j;
}

}  // namespace omni::vision
