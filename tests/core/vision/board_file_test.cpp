// Board files ("omnimeter.board" v1): the examples in share/boards load, each layout gives its
// points, and a bad file names the file and the field.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "core/common/error.hpp"
#include "core/io/atomic_file.hpp"
#include "core/vision/board_file.hpp"

using namespace omni;
using namespace omni::vision;

namespace {

std::string share(const std::string& rel) {
  const char* dir = std::getenv("OMNI_SHARE_DIR");
  return std::string(dir ? dir : "share") + "/" + rel;
}

std::string tmp_path(const std::string& name) {
  const char* dir = std::getenv("TMPDIR");
  return std::string(dir ? dir : "/tmp") + "/omni_board_test_" + std::to_string(::getpid()) + "_" +
         name;
}

// Writes `body` as a board file and returns load_board's message.
std::string refusal(const std::string& body) {
  const std::string path = tmp_path("bad.json");
  io::write_file_atomic(
      path, R"({"format": "omnimeter.board", "version": 1, "name": "b", )" + body + "}");
  try {
    load_board(path);
  } catch (const FormatError& e) {
    std::remove(path.c_str());
    return e.what();
  }
  std::remove(path.c_str());
  return "accepted";
}

}  // namespace

TEST_CASE("the example board files load with their layouts", "[files][board]") {
  const CalibrationBoard g = load_board(share("boards/visp-grid36.json"));
  CHECK(g.kind == CalibrationBoard::Kind::kCircleGrid);
  CHECK(g.circles.layout == CircleGrid::Layout::kSymmetric);
  CHECK(g.circles.rows == 6);
  CHECK(g.circles.cols == 6);
  CHECK(g.circles.pitch_m == 0.03);
  CHECK(g.circles.diameter_m == 0.02);
  const auto p = g.points_in_board();
  REQUIRE(p.size() == 36);
  CHECK(p[7].isApprox(Eigen::Vector3d(0.03, 0.03, 0)));
  CHECK(g.describe() == "symmetric circle grid 6 rows x 6 cols, pitch 30 mm, circles 20 mm");

  const CalibrationBoard a = load_board(share("boards/opencv-acircles-4x11.json"));
  CHECK(a.circles.layout == CircleGrid::Layout::kAsymmetric);
  const auto q = a.points_in_board();
  REQUIRE(q.size() == 44);
  // OpenCV's layout: ((2j + i mod 2)·pitch, i·pitch).
  CHECK(q[1].isApprox(Eigen::Vector3d(2 * 0.02, 0, 0)));
  CHECK(q[4].isApprox(Eigen::Vector3d(0.02, 0.02, 0)));
  CHECK(q[5].isApprox(Eigen::Vector3d(3 * 0.02, 0.02, 0)));
  CHECK(a.circles.neighbour_distance_m() == Approx(0.02 * std::sqrt(2.0)));

  const CalibrationBoard c = load_board(share("boards/checkerboard-9x6.json"));
  CHECK(c.kind == CalibrationBoard::Kind::kCheckerboard);
  CHECK(c.checkerboard.inner_cols == 9);
  CHECK(c.points_in_board().size() == 54);

  // Round trip through the file's JSON.
  for (const CalibrationBoard& b : {g, a, c}) {
    const std::string path = tmp_path("rt.json");
    io::write_file_atomic(path, board_file_json(b).dump(2));
    const CalibrationBoard back = load_board(path);
    std::remove(path.c_str());
    CHECK(back.describe() == b.describe());
    CHECK(back.name == b.name);
  }
}

TEST_CASE("a dot_target board reads its target file, relative to the board file",
          "[files][board]") {
  const CalibrationBoard d = load_board(share("boards/paper-7x7-target.json"));
  CHECK(d.kind == CalibrationBoard::Kind::kDotTarget);
  CHECK(d.type_name() == "dot_target");
  CHECK(d.target_file == "../targets/paper-7x7.json");
  CHECK(d.target.name == "paper-7x7");
  CHECK(d.target.rows == 7);
  CHECK(d.target.cue_dots.size() == 4);
  const auto p = d.points_in_board();
  REQUIRE(p.size() == 49);
  CHECK(p[8].isApprox(Eigen::Vector3d(0.015, 0.015, 0)));
  CHECK(d.describe() ==
        "dot target paper-7x7 7 rows x 7 cols, pitch 15 mm, dots 6 mm (4 cue dots of 9 mm not "
        "used)");
  // A board file beside its own copy of the target: the name is resolved from the board file's
  // folder, and written back as given (so it reads back from the same folder).
  const std::string dir = tmp_path("dot");
  std::filesystem::create_directories(dir);
  io::write_file_atomic(dir + "/my-target.json", io::read_file(share("targets/paper-7x7.json")));
  io::write_file_atomic(dir + "/b.json", R"({"format": "omnimeter.board", "version": 1,
      "name": "mine", "type": "dot_target", "target": "my-target.json"})");
  const CalibrationBoard mine = load_board(dir + "/b.json");
  CHECK(mine.target_path == dir + "/my-target.json");
  CHECK(mine.describe() == d.describe());
  io::write_file_atomic(dir + "/rt.json", board_file_json(mine).dump(2));
  const CalibrationBoard back = load_board(dir + "/rt.json");
  std::filesystem::remove_all(dir);
  CHECK(back.target_file == "my-target.json");
  CHECK(board_file_json(back) == board_file_json(mine));
}

TEST_CASE("a bad board file names the file and the field", "[files][board]") {
  const std::vector<std::pair<std::string, std::string>> cases{
      {R"("type": "dots")", "bad.json: type: expected \"checkerboard\""},
      {R"("type": "circles_symmetric", "rows": 6, "pitch_m": 0.03, "diameter_m": 0.02)",
       "bad.json: cols: missing"},
      {R"("type": "circles_symmetric", "rows": 1, "cols": 6, "pitch_m": 0.03, "diameter_m": 0.02)",
       "bad.json: rows: expected at least 2"},
      {R"("type": "circles_asymmetric", "rows": 2, "cols": 4, "pitch_m": 0.02, "diameter_m": 0.01)",
       "bad.json: rows: expected at least 3"},
      {R"("type": "circles_symmetric", "rows": 6, "cols": 6, "pitch_m": -1, "diameter_m": 0.02)",
       "bad.json: pitch_m: expected a positive pitch"},
      {R"("type": "circles_symmetric", "rows": 6, "cols": 6, "pitch_m": 0.03, "diameter_m": 0.03)",
       "bad.json: diameter_m: circles of 30 mm touch"},
      {R"("type": "circles_symmetric", "rows": 6, "cols": 6, "pitch_m": "3", "diameter_m": 0.02)",
       "bad.json: pitch_m: expected a number"},
      {R"("type": "checkerboard", "inner_cols": 9, "inner_rows": 6, "square_m": 0.02)",
       "bad.json: margin_m: missing"},
      {R"("type": "checkerboard", "inner_cols": 1, "inner_rows": 6, "square_m": 0.02, "margin_m": 0)",
       "bad.json: inner_cols: expected at least 2"},
      {R"("type": "dot_target")", "bad.json: target: missing"},
      {R"("type": "dot_target", "target": "")", "bad.json: target: expected the name of a target"},
      {R"("type": "dot_target", "target": "no-such-target.json")",
       "bad.json: target: the target file "},
  };
  for (const auto& [body, message] : cases) {
    INFO(body);
    CHECK_THAT(refusal(body), Catch::Matchers::Contains(message));
  }
}
