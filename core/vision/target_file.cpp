// Target file reading/writing (see target_file.hpp).
#include "core/vision/target_file.hpp"

#include <algorithm>
#include <set>

#include "core/common/error.hpp"
#include "core/io/atomic_file.hpp"
#include "core/io/json_file.hpp"
#include "core/vision/grid_symmetry.hpp"

namespace omni::vision {

void validate_target(const DotTarget& t) {
  if (t.rows < 2 || t.cols < 2) throw InvalidArgument("target: rows and cols must be >= 2");
  if (!(t.pitch_m > 0)) throw InvalidArgument("target: pitch_m must be > 0");
  if (!(t.dot_diameter_m > 0)) throw InvalidArgument("target: dot_diameter_m must be > 0");
  if (!(t.margin_m >= 0)) throw InvalidArgument("target: margin_m must be >= 0");
  if (t.cue_dots.empty()) throw InvalidArgument("target: cue.dots must not be empty");
  if (!(t.cue_dot_diameter_m >= 1.3 * t.dot_diameter_m))
    throw InvalidArgument("target: cue.dot_diameter_m must be >= 1.3 x dot_diameter_m");
  if (!(t.cue_dot_diameter_m < 0.7 * t.pitch_m))
    throw InvalidArgument("target: cue.dot_diameter_m must be < 0.7 x pitch_m (dots would touch)");
  if (!(t.margin_m >= 0.5 * t.cue_dot_diameter_m))
    throw InvalidArgument("target: margin_m must be at least half a cue dot diameter");
  std::set<std::pair<int, int>> seen;
  for (const auto& rc : t.cue_dots) {
    if (rc.first < 0 || rc.first >= t.rows || rc.second < 0 || rc.second >= t.cols)
      throw InvalidArgument("target: cue dot (" + std::to_string(rc.first) + ", " +
                            std::to_string(rc.second) + ") is outside the grid");
    if (!seen.insert(rc).second) throw InvalidArgument("target: cue dot listed twice");
  }
  if (cue_is_symmetric(t))
    throw InvalidArgument(
        "target: a rotation or mirror of the grid maps the cue dots onto themselves; the view's "
        "orientation could not be told");
}

DotTarget load_target(const std::string& path) {
  const io::JsonFile f = io::JsonFile::load(path, "omnimeter.target", 1);
  const auto& root = f.root();
  DotTarget t;
  t.name = f.has(root, "name") ? f.string(root, "name") : std::string("target");
  t.rows = f.integer(root, "rows");
  t.cols = f.integer(root, "cols");
  t.pitch_m = f.number(root, "pitch_m");
  t.dot_diameter_m = f.number(root, "dot_diameter_m");
  t.cue_dot_diameter_m = f.number(root, "cue.dot_diameter_m");
  t.margin_m = f.number_or(root, "margin_m", t.margin_m);
  if (f.has(root, "reference_point_m"))
    t.reference_point_in_target = f.vec3(root, "reference_point_m");
  const auto& dots = f.at(root, "cue.dots");
  if (!dots.is_array()) f.fail("cue.dots", "expected an array of [row, col] pairs");
  t.cue_dots.clear();
  for (size_t i = 0; i < dots.size(); ++i) {
    const auto& d = dots[i];
    const std::string field = "cue.dots[" + std::to_string(i) + "]";
    if (!d.is_array() || d.size() != 2 || !d[0].is_number_integer() || !d[1].is_number_integer())
      f.fail(field, "expected [row, col] integers");
    t.cue_dots.emplace_back(d[0].get<int>(), d[1].get<int>());
  }
  try {
    validate_target(t);
  } catch (const InvalidArgument& e) {
    f.fail("", e.what());
  }
  return t;
}

void save_target(const std::string& path, const DotTarget& t) {
  validate_target(t);
  nlohmann::json j = io::make_document("omnimeter.target", 1);
  j["name"] = t.name;
  j["rows"] = t.rows;
  j["cols"] = t.cols;
  j["pitch_m"] = t.pitch_m;
  j["dot_diameter_m"] = t.dot_diameter_m;
  nlohmann::json cue;
  cue["dot_diameter_m"] = t.cue_dot_diameter_m;
  cue["dots"] = nlohmann::json::array();
  for (const auto& rc : t.cue_dots) cue["dots"].push_back({rc.first, rc.second});
  j["cue"] = cue;
  j["margin_m"] = t.margin_m;
  j["reference_point_m"] = {t.reference_point_in_target.x(), t.reference_point_in_target.y(),
                            t.reference_point_in_target.z()};
  io::write_file_atomic(path, j.dump(2) + "\n");
}

}  // namespace omni::vision
