// Fuzz harness: the board file (core/vision/board_file.hpp). Documented error: FormatError.
// Property: a board that loads is written (board_file_json) and loads again as the same board.
// A dot_target board names a target file relative to itself: a valid one is written beside the
// input as "target.json" (the corpus's dot_target seeds name it), so inputs reach the target's
// own reader too.
#include <fstream>

#include "core/vision/board_file.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {

constexpr char kTarget[] = R"({"format": "omnimeter.target", "version": 1, "name": "paper-7x7",
 "rows": 7, "cols": 7, "pitch_m": 0.015, "dot_diameter_m": 0.006,
 "cue": {"dot_diameter_m": 0.009, "dots": [[0, 0], [0, 1], [1, 0], [0, 2]]},
 "margin_m": 0.015, "reference_point_m": [0, 0, 0]})";

void write_target_once() {
  static const bool written = [] {
    std::ofstream(omni::fuzz::scratch_dir() + "/target.json", std::ios::trunc) << kTarget;
    return true;
  }();
  (void)written;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using omni::vision::CalibrationBoard;
  write_target_once();
  omni::fuzz::load_and_round_trip(
      "board.json", data, size, omni::vision::load_board,
      [](const std::string& path, const CalibrationBoard& b) {
        std::ofstream(path, std::ios::trunc) << omni::vision::board_file_json(b).dump();
      },
      [](const CalibrationBoard& a, const CalibrationBoard& b) {
        return a.kind == b.kind && a.describe() == b.describe() && a.name == b.name &&
               a.points_in_board() == b.points_in_board();
      });
  return 0;
}
