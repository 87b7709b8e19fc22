#include "core/sim/experiment_plan.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "core/common/error.hpp"
#include "core/sim/visibility.hpp"

namespace omni::sim {
namespace {

constexpr double kDeg = M_PI / 180.0;
/// The aux cameras must see the board's face within this angle to detect its corners.
constexpr double kBoardMaxObliquityRad = 55.0 * kDeg;

Eigen::Vector3d grid_centre(const DotTarget& t) {
  return {0.5 * (t.cols - 1) * t.pitch_m, 0.5 * (t.rows - 1) * t.pitch_m, 0.0};
}

// A target pose whose reference point is at `ref_point_in_ref`, oriented by `rotation`.
Rigid3d target_at_reference(const DotTarget& t, const Eigen::Matrix3d& rotation,
                            const Eigen::Vector3d& ref_point_in_ref) {
  return make_rigid<double>(rotation, ref_point_in_ref - rotation * t.reference_point_in_target);
}

class Planner {
 public:
  Planner(const Rig& rig, const PlanOptions& o, uint64_t experiment_id)
      : rig_(rig), opt_(o), experiment_id_(experiment_id) {
    aim_limits_ = rig.limits;
    aim_limits_.tilt.min_rad = std::max(aim_limits_.tilt.min_rad, -90.0 * kDeg);
    aim_limits_.tilt.max_rad = std::min(aim_limits_.tilt.max_rad, 90.0 * kDeg);
  }

  // Starts a new stage position at true angles; draws its encoder readings.
  PlannedFrame step(double pan_rad, double tilt_rad, const std::string& tag) {
    PlannedFrame f;
    f.step = next_step_++;
    f.tag = tag;
    f.time_s = f.step * rig_.frame_interval_s;
    f.pan_true_rad = pan_rad;
    f.tilt_true_rad = tilt_rad;
    std::mt19937_64 rng(mix_seed(opt_.seed, experiment_id_, static_cast<uint64_t>(f.step)));
    std::normal_distribution<double> normal(0.0, 1.0);
    const double n1 = normal(rng);
    const double n2 = normal(rng);
    f.pan_reading_rad = encoder_reading(rig_.stage.encoder1, rig_.pan_noise, pan_rad, n1);
    f.tilt_reading_rad = encoder_reading(rig_.stage.encoder2, rig_.tilt_noise, tilt_rad, n2);
    f.ref_from_cam = rig_.stage.ref_from_cam(pan_rad, tilt_rad);
    return f;
  }

  // Camera `cam` (main or fixed) at the stage position of `f`: cam_from_ref.
  Rigid3d cam_from_ref(const PlannedFrame& f, const SimCamera& cam) const {
    return cam.name == rig_.main.name ? f.ref_from_cam.inverse() : cam.ref_from_cam.inverse();
  }

  SceneObject dot_object(const PlannedFrame& f, const SimCamera& cam, const std::string& name,
                         const Rigid3d& ref_from_target) const {
    SceneObject o;
    o.name = name;
    o.pattern = rig_.target;
    o.cam_from_object = cam_from_ref(f, cam) * ref_from_target;
    o.reference_point_in_ref_m = ref_from_target * rig_.target.reference_point_in_target;
    o.fully_in_view = all_dots_in_image(cam.intrinsics, cam.width_px, cam.height_px,
                                        o.cam_from_object, rig_.target);
    return o;
  }

  // Aims the true stage so the principal ray passes through `p_in_ref`, near the last aim.
  std::pair<double, double> aim(const Eigen::Vector3d& p_in_ref) {
    const auto a =
        rig_.stage.aim(p_in_ref, Eigen::Vector3d::UnitZ(), last_pan_, last_tilt_, aim_limits_);
    if (!a) throw Error("simulation: no aim within the stage limits reaches a target point");
    last_pan_ = a->pan_rad;
    last_tilt_ = a->tilt_rad;
    return {a->pan_rad, a->tilt_rad};
  }

  // A main-camera frame that looks at one measuring target placed at `ref_from_target`.
  PlannedFrame target_frame(const Rigid3d& ref_from_target, const std::string& tag) {
    const auto [pan, tilt] = aim(ref_from_target * grid_centre(rig_.target));
    PlannedFrame f = step(pan, tilt, tag);
    f.camera = rig_.main.name;
    f.objects.push_back(dot_object(f, rig_.main, "target", ref_from_target));
    return f;
  }

  const Rig& rig() const { return rig_; }
  const PlanOptions& options() const { return opt_; }

 private:
  const Rig& rig_;
  const PlanOptions& opt_;
  uint64_t experiment_id_;
  TrueAngleLimits aim_limits_;
  int next_step_ = 0;
  double last_pan_ = 0, last_tilt_ = 0;
};

void plan_calib_outside(Planner& p, std::vector<PlannedFrame>* out) {
  const Rig& rig = p.rig();
  const int n = static_cast<int>(std::lround(360.0 / p.options().step_deg));
  for (int sweep = 0; sweep < 2; ++sweep) {
    for (int i = 0; i < n; ++i) {
      const double angle = i * p.options().step_deg * kDeg;
      const PlannedFrame base =
          sweep == 0 ? p.step(angle, 0.0, "axis1") : p.step(0.0, angle, "axis2");
      for (const SimCamera& cam : rig.aux) {
        const Rigid3d cam_from_board =
            p.cam_from_ref(base, cam) * base.ref_from_cam * rig.cam_from_board;
        if (!board_visible(cam.intrinsics, cam.width_px, cam.height_px, cam_from_board, rig.board,
                           kBoardMaxObliquityRad)) {
          continue;
        }
        PlannedFrame f = base;
        f.camera = cam.name;
        SceneObject o;
        o.name = "board";
        o.pattern = rig.board;
        o.cam_from_object = cam_from_board;
        o.reference_point_in_ref_m = (base.ref_from_cam * rig.cam_from_board).translation();
        f.objects.push_back(o);
        out->push_back(std::move(f));
      }
    }
  }
  // The seed's step 5: main camera and aux1 see the link target at zero angles.
  const PlannedFrame base = p.step(0.0, 0.0, "link");
  const StaticTarget& link = rig.static_target(rig.link_target);
  for (const SimCamera* cam : {&rig.main, &rig.aux.front()}) {
    PlannedFrame f = base;
    f.camera = cam->name;
    f.objects.push_back(p.dot_object(f, *cam, link.name, link.ref_from_target));
    out->push_back(std::move(f));
  }
}

// Half the field of view [rad] across the image's narrower half-width (u) and half-height (v),
// from the principal point, without distortion.
std::pair<double, double> half_fov_rad(const SimCamera& c) {
  const camera::Intrinsicsd& k = c.intrinsics;
  const double hu = std::min(k.u0, c.width_px - 1.0 - k.u0);
  const double hv = std::min(k.v0, c.height_px - 1.0 - k.v0);
  return {std::atan(hu / k.px), std::atan(hv / k.py)};
}

void plan_calib_inside(Planner& p, std::vector<PlannedFrame>* out) {
  const Rig& rig = p.rig();
  // The seed-like grid, ±6° of pan and ±4° of tilt, shrunk for a lens too narrow to keep the
  // aimed target in view over it (half field of view below 10° across, 7.5° up and down); the
  // reference rig (10.1°, 7.6°) keeps the full grid.
  const auto [half_u, half_v] = half_fov_rad(rig.main);
  const double pan_scale = std::min(1.0, half_u / (10.0 * kDeg));
  const double tilt_scale = std::min(1.0, half_v / (7.5 * kDeg));
  for (const StaticTarget& aimed : rig.static_targets) {
    const auto [pan0, tilt0] = p.aim(aimed.ref_from_target * grid_centre(rig.target));
    for (const double dt_deg : {-4.0, 0.0, 4.0}) {
      for (const double dp_deg : {-6.0, -3.0, 0.0, 3.0, 6.0}) {
        PlannedFrame f = p.step(pan0 + pan_scale * dp_deg * kDeg,
                                tilt0 + tilt_scale * dt_deg * kDeg, aimed.name);
        f.camera = rig.main.name;
        for (const StaticTarget& t : rig.static_targets) {
          const Rigid3d cam_from_target = f.ref_from_cam.inverse() * t.ref_from_target;
          if (any_dot_in_image(rig.main.intrinsics, rig.main.width_px, rig.main.height_px,
                               cam_from_target, rig.target)) {
            f.objects.push_back(p.dot_object(f, rig.main, t.name, t.ref_from_target));
          }
        }
        out->push_back(std::move(f));
      }
    }
  }
}

void plan_t2(Planner& p, std::vector<PlannedFrame>* out) {
  const std::vector<double>& d = rail_distances_m();
  const double mid = 0.5 * d.back();
  // Across the line of sight (x), 1.5 m ahead, 0.1 m below the camera (y down).
  const Eigen::Vector3d rail_mid(0.0, 0.1, 1.5);
  const Eigen::Matrix3d rotation = facing_rotation(rail_mid);
  for (const double dk : d) {
    const Eigen::Vector3d ref_point = rail_mid + Eigen::Vector3d::UnitX() * (dk - mid);
    out->push_back(
        p.target_frame(target_at_reference(p.rig().target, rotation, ref_point), "rail"));
  }
}

void plan_r29(Planner& p, std::vector<PlannedFrame>* out) {
  for (int k = 0; k < 29; ++k) {
    const double pan = (-180.0 + (k + 0.5) * 360.0 / 29.0) * kDeg;
    const double elevation = 45.0 * std::sin(1.9 * k + 0.4) * kDeg;
    const double range_m = 1.35 + 0.5 * (0.5 + 0.5 * std::sin(0.77 * k + 1.1));
    const Eigen::Vector3d dir = ideal_direction(pan, elevation);
    const Eigen::Vector3d extra(0.12 * std::sin(1.0 * k), 0.12 * std::cos(1.3 * k),
                                0.05 * std::sin(2.0 * k));
    const Eigen::Matrix3d rotation =
        facing_rotation(dir) * Eigen::AngleAxisd(extra.norm(), extra.normalized()).matrix();
    const Eigen::Vector3d centre = range_m * dir;
    const Rigid3d ref_from_target =
        make_rigid<double>(rotation, centre - rotation * grid_centre(p.rig().target));
    out->push_back(p.target_frame(ref_from_target, "room"));
  }
}

void plan_v7(Planner& p, std::vector<PlannedFrame>* out) {
  // Endpoint lines in a 4 m × 4 m × 2.4 m room (station at its centre, y down): the 4 space
  // diagonals through the station, a floor-level face diagonal, a line along the front wall and a
  // vertical line in a corner. Each carries 5 nested lengths centred on the line's midpoint.
  struct Line {
    Eigen::Vector3d a, b;
  };
  const std::vector<Line> lines = {
      {{1.8, -1.0, 1.8}, {-1.8, 1.0, -1.8}},   {{1.8, -1.0, -1.8}, {-1.8, 1.0, 1.8}},
      {{-1.8, -1.0, 1.8}, {1.8, 1.0, -1.8}},   {{-1.8, -1.0, -1.8}, {1.8, 1.0, 1.8}},
      {{-1.8, 0.8, -1.8}, {1.8, 0.8, 1.8}},    {{-1.8, 0.0, 1.8}, {1.8, 0.0, 1.8}},
      {{-1.5, -1.0, -1.5}, {-1.5, 1.0, -1.5}},
  };
  const double fractions[] = {0.4, 0.55, 0.7, 0.85, 1.0};
  for (size_t l = 0; l < lines.size(); ++l) {
    const Eigen::Vector3d mid = 0.5 * (lines[l].a + lines[l].b);
    const Eigen::Vector3d half = 0.5 * (lines[l].b - lines[l].a);
    for (int i = 0; i < 5; ++i) {
      for (int e = 0; e < 2; ++e) {
        const Eigen::Vector3d end = mid + (e == 0 ? -1.0 : 1.0) * fractions[i] * half;
        const std::string tag = "V7 line" + std::to_string(l + 1) + " length" +
                                std::to_string(i + 1) + " end" + std::to_string(e + 1);
        out->push_back(
            p.target_frame(target_at_reference(p.rig().target, facing_rotation(end), end), tag));
      }
    }
  }
}

}  // namespace

Eigen::Vector3d ideal_direction(double pan_rad, double elevation_rad) {
  return {std::sin(pan_rad) * std::cos(elevation_rad), -std::sin(elevation_rad),
          std::cos(pan_rad) * std::cos(elevation_rad)};
}

uint64_t mix_seed(uint64_t seed, uint64_t a, uint64_t b) {
  uint64_t z = seed;
  for (const uint64_t v : {a, b}) {
    z += 0x9E3779B97F4A7C15ull + v * 0xD1B54A32D192ED03ull;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
  }
  return z;
}

double encoder_reading(const EncoderModel& model, const EncoderNoise& noise, double true_rad,
                       double normal01) {
  double r = model.reading_from_true(true_rad) + noise.sigma_rad * normal01;
  if (noise.resolution_rad > 0) r = std::round(r / noise.resolution_rad) * noise.resolution_rad;
  return r;
}

const std::vector<std::string>& experiment_names() {
  static const std::vector<std::string> names{"calib-outside", "calib-inside", "T2", "R29", "V7"};
  return names;
}

const std::vector<double>& rail_distances_m() {
  static const std::vector<double> d{0.0,    0.0785, 0.1668, 0.2734, 0.4037,
                                     1.4245, 1.5018, 1.6123, 1.7406, 1.8714};
  return d;
}

void PlanOptions::check() const {
  const auto& names = experiment_names();
  if (std::find(names.begin(), names.end(), experiment) == names.end()) {
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
    throw InvalidArgument("unknown experiment \"" + experiment + "\" (expected one of " + list +
                          ")");
  }
  if (!(step_deg > 0 && step_deg <= 90)) {
    throw InvalidArgument("step_deg must be in (0, 90], got " + std::to_string(step_deg));
  }
  const double n = 360.0 / step_deg;
  if (std::abs(n - std::round(n)) > 1e-6) {
    throw InvalidArgument("step_deg must divide 360, got " + std::to_string(step_deg));
  }
}

std::vector<PlannedFrame> plan_experiment(const Rig& rig, const PlanOptions& options) {
  options.check();
  if (rig.aux.empty() && options.experiment == "calib-outside") {
    throw InvalidArgument("rig " + rig.name + " has no auxiliary cameras for calib-outside");
  }
  const auto& names = experiment_names();
  const uint64_t id = static_cast<uint64_t>(
      std::find(names.begin(), names.end(), options.experiment) - names.begin());
  Planner planner(rig, options, id);
  std::vector<PlannedFrame> frames;
  if (options.experiment == "calib-outside") plan_calib_outside(planner, &frames);
  if (options.experiment == "calib-inside") plan_calib_inside(planner, &frames);
  if (options.experiment == "T2") plan_t2(planner, &frames);
  if (options.experiment == "R29") plan_r29(planner, &frames);
  if (options.experiment == "V7") plan_v7(planner, &frames);
  return frames;
}

}  // namespace omni::sim
