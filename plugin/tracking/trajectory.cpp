#include "plugin/tracking/trajectory.hpp"

#include <algorithm>
#include <cmath>

#include "core/common/error.hpp"
#include "core/io/json_file.hpp"
#include "core/sim/experiment_plan.hpp"

namespace omni::tracking {

namespace {
constexpr double kDeg = 3.14159265358979323846 / 180.0;
}

Trajectory Trajectory::load(const std::string& path) {
  const io::JsonFile f = io::JsonFile::load(path, "omnimeter.trajectory", 1);
  const nlohmann::json& root = f.root();
  Trajectory t;
  if (f.has(root, "description")) t.description_ = f.string(root, "description");
  t.duration_s_ = f.number(root, "duration_s");
  if (!(t.duration_s_ > 0.0)) f.fail("duration_s", "must be > 0");
  const nlohmann::json& path_node = f.at(root, "path");
  const std::string type = f.string(path_node, "type", "path");
  if (type == "polyline") {
    t.kind_ = Kind::kPolyline;
    const nlohmann::json& pts = f.at(path_node, "points", "path");
    if (!pts.is_array() || pts.empty()) f.fail("path.points", "must be a non-empty array");
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const std::string where = "path.points[" + std::to_string(i) + "]";
      const double ts = f.number(pts[i], "t_s", where);
      const Eigen::Vector3d p = f.vec3(pts[i], "p_mm", where) * 1e-3;
      if (!t.points_.empty() && ts < t.points_.back().first) {
        f.fail(where + ".t_s", "times must not decrease");
      }
      t.points_.emplace_back(ts, p);
    }
  } else if (type == "circle") {
    t.kind_ = Kind::kCircle;
    t.circle_centre_ = f.vec3(path_node, "centre_mm", "path") * 1e-3;
    t.radius_m_ = f.number(path_node, "radius_mm", "path") * 1e-3;
    if (!(t.radius_m_ > 0.0)) f.fail("path.radius_mm", "must be > 0");
    t.start_rad_ = f.number_or(path_node, "start_deg", 0.0, "path") * kDeg;
    t.rate_rad_s_ = f.number(path_node, "rate_deg_s", "path") * kDeg;
  } else {
    f.fail("path.type", "expected \"polyline\" or \"circle\", got \"" + type + "\"");
  }
  const std::string orientation =
      f.has(root, "orientation") ? f.string(root, "orientation") : std::string("fixed");
  if (orientation != "fixed" && orientation != "face_station") {
    f.fail("orientation", "expected \"fixed\" or \"face_station\"");
  }
  t.face_station_ = orientation == "face_station";
  if (f.has(root, "occlusions")) {
    const nlohmann::json& occ = f.at(root, "occlusions");
    if (!occ.is_array()) f.fail("occlusions", "must be an array");
    for (std::size_t i = 0; i < occ.size(); ++i) {
      const std::string where = "occlusions[" + std::to_string(i) + "]";
      const double a = f.number(occ[i], "from_s", where);
      const double b = f.number(occ[i], "to_s", where);
      if (!(b > a)) f.fail(where, "to_s must be after from_s");
      t.occlusions_.emplace_back(a, b);
    }
  }
  return t;
}

Trajectory Trajectory::stationary(const Eigen::Vector3d& centre_in_ref, double duration_s) {
  if (!centre_in_ref.allFinite() || !(duration_s > 0.0)) {
    throw InvalidArgument("Trajectory::stationary: needs a finite centre and a duration > 0");
  }
  Trajectory t;
  t.description_ = "stationary";
  t.duration_s_ = duration_s;
  t.points_ = {{0.0, centre_in_ref}};
  t.face_station_ = true;
  return t;
}

Eigen::Vector3d Trajectory::centre_at(double t_s) const {
  const double t = std::clamp(t_s, 0.0, duration_s_);
  if (kind_ == Kind::kCircle) {
    const double phi = start_rad_ + rate_rad_s_ * t;
    return circle_centre_ + radius_m_ * Eigen::Vector3d(std::sin(phi), 0.0, std::cos(phi));
  }
  if (t <= points_.front().first) return points_.front().second;
  if (t >= points_.back().first) return points_.back().second;
  // Last point at or before t; a jump (two points at one time) takes the later one.
  std::size_t i = 0;
  while (i + 1 < points_.size() && points_[i + 1].first <= t) ++i;
  const auto& a = points_[i];
  const auto& b = points_[i + 1];
  const double w = (t - a.first) / (b.first - a.first);
  return a.second + w * (b.second - a.second);
}

Eigen::Matrix3d Trajectory::attitude_facing(const Eigen::Vector3d& centre) const {
  // z away from the station, x horizontal (⊥ to R's y, which points down), y = z × x (down-ish).
  Eigen::Vector3d z = centre;
  z.y() = 0.0;
  if (z.norm() < 1e-9) z = Eigen::Vector3d::UnitZ();
  return sim::facing_rotation(z);
}

Rigid3d Trajectory::ref_from_target(double t_s, const Eigen::Vector3d& centre_in_target) const {
  const Eigen::Vector3d c = centre_at(t_s);
  const Eigen::Matrix3d r = attitude_facing(face_station_ ? c : centre_at(0.0));
  return make_rigid<double>(r, c - r * centre_in_target);
}

bool Trajectory::occluded(double t_s) const {
  for (const auto& [a, b] : occlusions_) {
    if (t_s >= a && t_s < b) return true;
  }
  return false;
}

}  // namespace omni::tracking
