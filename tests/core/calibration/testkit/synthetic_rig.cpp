#include "tests/core/calibration/testkit/synthetic_rig.hpp"

#include <cmath>

#include "core/camera/kdu_fit.hpp"

namespace omni::testkit {
namespace {

constexpr double kDeg = M_PI / 180.0;

camera::Intrinsicsd paper_camera() {
  camera::Intrinsicsd c{7272.7, 7272.7, 1299.0, 969.5, 0.08, 0.0};
  c.kdu = camera::fit_kdu(camera::Camera{"main", c, 2592, 1944}).kdu;
  return c;
}

// Camera at `centre` looking at `look_at`, y roughly along `down`.
Rigid3d cam_from_world_looking(const Eigen::Vector3d& centre, const Eigen::Vector3d& look_at,
                               const Eigen::Vector3d& down) {
  const Eigen::Vector3d z = (look_at - centre).normalized();
  const Eigen::Vector3d x = down.cross(z).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d world_from_cam_r;
  world_from_cam_r.col(0) = x;
  world_from_cam_r.col(1) = y;
  world_from_cam_r.col(2) = z;
  return make_rigid<double>(world_from_cam_r, centre).inverse();
}

bool in_image(const SyntheticRig& rig, const Eigen::Vector2d& uv, double margin = 20) {
  return uv.x() > margin && uv.y() > margin && uv.x() < rig.width - margin &&
         uv.y() < rig.height - margin;
}

double true_angle(const EncoderModel& m, double reading, double sigma, std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return m.true_from_reading(reading) + (sigma > 0 ? sigma * n(rng) : 0.0);
}

}  // namespace

std::vector<Eigen::Vector3d> dot_grid_points() {
  std::vector<Eigen::Vector3d> out;
  for (int r = 0; r < 7; ++r)
    for (int c = 0; c < 7; ++c) out.emplace_back(0.015 * c, 0.015 * r, 0.0);
  return out;
}

SyntheticRig make_rig(bool harmonics) {
  SyntheticRig rig;
  // Axis 1 ≈ up (−y), tilted 0.9° towards x; 45 mm left of and 25 mm behind the camera.
  const Eigen::Vector3d n1 =
      rotation_about<double>(Eigen::Vector3d::UnitZ(), 0.9 * kDeg) * Eigen::Vector3d(0, -1, 0);
  const Eigen::Vector3d o1(-0.045, 0.0, -0.025);
  // Axis 2 ≈ x, 0.3° from perpendicular to axis 1, 80 mm below the camera, 1.5 mm from axis 1.
  const Eigen::Vector3d e2 = n1.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d n2 =
      (std::cos(0.3 * kDeg) * (-e2) + std::sin(0.3 * kDeg) * n1).normalized();
  const Eigen::Vector3d foot = o1 + n1 * (-0.08);
  const Eigen::Vector3d o2 = foot + 0.0015 * n1.cross(n2).normalized() + n2 * 0.03;
  rig.truth.axis1 = AxisLine::make(n1, o1);
  rig.truth.axis2 = AxisLine::make(n2, o2);
  if (harmonics) {
    rig.truth.encoder1.scale = 1 + 5e-5;
    rig.truth.encoder1.amplitude_rad = {0.008 * kDeg, 0.003 * kDeg};
    rig.truth.encoder1.phase_rad = {0.7, -1.9};
    rig.truth.encoder2.scale = 1 - 5e-5;
    rig.truth.encoder2.amplitude_rad = {0.008 * kDeg, 0.003 * kDeg};
    rig.truth.encoder2.phase_rad = {2.3, 0.4};
  }
  rig.repeatability_rad = 0.001 * kDeg;
  rig.main_camera = paper_camera();

  // Board on the moving part: 8×5 inner corners, 20 mm squares, facing forward (+z of R).
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 8; ++j) rig.board_points.emplace_back(0.02 * j, 0.02 * i, 0.0);
  Eigen::Matrix3d ref_from_board_r;
  ref_from_board_r.col(0) = Eigen::Vector3d::UnitX();
  ref_from_board_r.col(1) = -Eigen::Vector3d::UnitY();
  ref_from_board_r.col(2) = -Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d board_centre(-0.02, 0.10, 0.03);
  rig.ref_from_board = make_rigid<double>(
      ref_from_board_r, board_centre - ref_from_board_r * Eigen::Vector3d(0.07, 0.04, 0));

  // Four aux cameras 90° apart about axis 1, 1 m from it at the board's height.
  const Eigen::Vector3d hub = o1 + n1 * n1.dot(board_centre - o1);
  const Eigen::Vector3d ez = (Eigen::Vector3d::UnitZ() - n1 * n1.z()).normalized();
  for (int c = 0; c < 4; ++c) {
    const Eigen::Vector3d dir = rotation_about<double>(n1, c * 90.0 * kDeg) * ez;
    rig.aux_from_ref.push_back(cam_from_world_looking(hub + 1.0 * dir, hub, -n1));
    rig.aux_cameras.push_back(paper_camera());
  }
  // Link target between the main camera and aux 0, 0.55 m ahead, facing the main camera.
  rig.link_points = dot_grid_points();
  rig.ref_from_link =
      make_rigid<double>(Eigen::Matrix3d::Identity(), Eigen::Vector3d(-0.045, -0.045, 0.55));
  return rig;
}

OutsideInData simulate_outside_in(const SyntheticRig& rig, std::mt19937& rng,
                                  const SweepOptions& opt) {
  std::normal_distribution<double> px_noise(0.0, rig.pixel_sigma_px);
  OutsideInData d;
  d.aux_cameras = rig.aux_cameras;
  d.board_points = rig.board_points;
  d.main_camera = rig.main_camera;
  d.link_points = rig.link_points;
  d.link_camera = 0;
  int step = 0;
  for (int axis = 1; axis <= 2; ++axis) {
    const double step_deg = axis == 1 ? opt.pan_step_deg : opt.tilt_step_deg;
    const double range_deg = axis == 1 ? opt.pan_range_deg : opt.tilt_range_deg;
    const int n = static_cast<int>(std::round(range_deg / step_deg));
    for (int i = 0; i < n; ++i, ++step) {
      const double reading = (i * step_deg - (range_deg < 360.0 ? range_deg / 2 : 0.0)) * kDeg;
      const double pan_r = axis == 1 ? reading : 0.0;
      const double tilt_r = axis == 2 ? reading : 0.0;
      const double pan = true_angle(rig.truth.encoder1, pan_r, rig.repeatability_rad, rng);
      const double tilt = true_angle(rig.truth.encoder2, tilt_r, rig.repeatability_rad, rng);
      const Rigid3d ref_from_board_now = rig.truth.ref_from_cam(pan, tilt) * rig.ref_from_board;
      for (size_t c = 0; c < rig.aux_cameras.size(); ++c) {
        const Rigid3d cam_from_board = rig.aux_from_ref[c] * ref_from_board_now;
        // Board front faces −z_B; the camera must look at the front within 60°.
        const Eigen::Vector3d z_b = cam_from_board.linear().col(2);
        const Eigen::Vector3d to_board = cam_from_board.translation().normalized();
        if (z_b.dot(to_board) < std::cos(60.0 * kDeg)) continue;
        BoardView v;
        v.camera = static_cast<int>(c);
        v.step = step;
        v.sweep_axis = axis;
        v.pan_reading_rad = pan_r;
        v.tilt_reading_rad = tilt_r;
        bool visible = true;
        for (const auto& X : rig.board_points) {
          const Eigen::Vector3d p = cam_from_board * X;
          Eigen::Vector2d uv = rig.aux_cameras[c].project(p);
          if (p.z() <= 0 || !in_image(rig, uv)) {
            visible = false;
            break;
          }
          uv += Eigen::Vector2d(px_noise(rng), px_noise(rng));
          v.corners_px.push_back(uv);
        }
        if (visible) d.views.push_back(std::move(v));
      }
    }
  }
  for (const auto& X : rig.link_points) {
    d.link_in_main_px.push_back(rig.main_camera.project(rig.ref_from_link * X) +
                                Eigen::Vector2d(px_noise(rng), px_noise(rng)));
    d.link_in_aux_px.push_back(
        rig.aux_cameras[0].project(rig.aux_from_ref[0] * rig.ref_from_link * X) +
        Eigen::Vector2d(px_noise(rng), px_noise(rng)));
  }
  return d;
}

std::vector<Rigid3d> place_targets(const SyntheticRig& rig,
                                   const std::vector<std::pair<double, double>>& pan_tilt_deg,
                                   double distance_m) {
  std::vector<Rigid3d> out;
  for (const auto& [pan, tilt] : pan_tilt_deg) {
    const Rigid3d ref_from_cam = rig.truth.ref_from_cam(pan * kDeg, tilt * kDeg);
    // Target centred on the optical axis, facing the camera (its z along the optical axis),
    // turned 10° about its x so that it is not fronto-parallel.
    const Eigen::Matrix3d r = rotation_about<double>(Eigen::Vector3d::UnitX(), 10 * kDeg);
    const Eigen::Vector3d centre(0, 0, distance_m);
    const Rigid3d cam_from_target =
        make_rigid<double>(r, centre - r * Eigen::Vector3d(0.045, 0.045, 0));
    out.push_back(ref_from_cam * cam_from_target);
  }
  return out;
}

InsideOutData simulate_inside_out(const SyntheticRig& rig, const std::vector<Rigid3d>& targets,
                                  const std::vector<std::pair<double, double>>& readings_deg,
                                  std::mt19937& rng) {
  std::normal_distribution<double> px_noise(0.0, rig.pixel_sigma_px);
  InsideOutData d;
  d.camera = rig.main_camera;
  const auto pts = dot_grid_points();
  for (size_t j = 0; j < targets.size(); ++j) d.targets.push_back(pts);
  for (size_t r = 0; r < readings_deg.size(); ++r) {
    const auto [pan_deg, tilt_deg] = readings_deg[r];
    const double pan_r = pan_deg * kDeg, tilt_r = tilt_deg * kDeg;
    const double pan = true_angle(rig.truth.encoder1, pan_r, rig.repeatability_rad, rng);
    const double tilt = true_angle(rig.truth.encoder2, tilt_r, rig.repeatability_rad, rng);
    const Rigid3d cam_from_ref = rig.truth.ref_from_cam(pan, tilt).inverse();
    for (size_t j = 0; j < targets.size(); ++j) {
      TargetView v;
      v.target = static_cast<int>(j);
      v.pan_reading_rad = pan_r;
      v.tilt_reading_rad = tilt_r;
      v.frame = "reading " + std::to_string(r + 1);  // its views share the reading's error
      bool visible = true;
      for (size_t k = 0; k < pts.size(); ++k) {
        const Eigen::Vector3d p = cam_from_ref * targets[j] * pts[k];
        Eigen::Vector2d uv = rig.main_camera.project(p);
        if (p.z() <= 0 || !in_image(rig, uv)) {
          visible = false;
          break;
        }
        v.point_ids.push_back(static_cast<int>(k));
        v.points_px.push_back(uv + Eigen::Vector2d(px_noise(rng), px_noise(rng)));
      }
      if (visible) d.views.push_back(std::move(v));
    }
  }
  return d;
}

double encoder_curve_error(const EncoderModel& truth, const EncoderModel& est, double lo_rad,
                           double hi_rad) {
  double worst = 0;
  for (int i = 0; i <= 720; ++i) {
    const double r = lo_rad + (hi_rad - lo_rad) * i / 720.0;
    worst = std::max(worst, std::abs(truth.error_at(r) - est.error_at(r)));
  }
  return worst;
}

double reconstruction_spread(const TwoAxisModel& est, const TwoAxisModel& truth) {
  std::vector<Eigen::Vector3d> errs;
  for (double pan = -180; pan < 180; pan += 10) {
    for (double tilt : {-30.0, 0.0, 30.0}) {
      const double a = pan * kDeg, b = tilt * kDeg;
      const Rigid3d true_ref_from_cam = truth.ref_from_cam_readings(a, b);
      const Eigen::Vector3d p_in_ref = true_ref_from_cam * Eigen::Vector3d(0.05, -0.03, 2.0);
      const Eigen::Vector3d p_in_cam = true_ref_from_cam.inverse() * p_in_ref;
      errs.push_back(est.ref_from_cam_readings(a, b) * p_in_cam - p_in_ref);
    }
  }
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& e : errs) mean += e;
  mean /= static_cast<double>(errs.size());
  double sq = 0;
  for (const auto& e : errs) sq += (e - mean).squaredNorm();
  return std::sqrt(sq / errs.size());
}

std::vector<Rigid3d> four_targets(const SyntheticRig& rig) {
  return place_targets(rig, {{0, 0}, {90, 5}, {180, -5}, {270, 0}}, 2.0);
}

std::vector<std::pair<double, double>> readings_around(const std::vector<double>& pan_centres_deg,
                                                       double pan_half_deg, double pan_step_deg,
                                                       double tilt_step_deg) {
  std::vector<std::pair<double, double>> readings;
  for (double pc : pan_centres_deg)
    for (double dp = -pan_half_deg; dp <= pan_half_deg; dp += pan_step_deg)
      for (double t = -6; t <= 6; t += tilt_step_deg) readings.emplace_back(pc + dp, t);
  return readings;
}

}  // namespace omni::testkit
