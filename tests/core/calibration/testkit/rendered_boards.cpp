#include "tests/core/calibration/testkit/rendered_boards.hpp"

#include <Eigen/Geometry>
#include <cmath>

namespace omni::testkit {

DotTarget plain_circle_grid(int rows, int cols, double pitch_m, double diameter_m) {
  DotTarget t;
  t.rows = rows;
  t.cols = cols;
  t.pitch_m = pitch_m;
  t.dot_diameter_m = diameter_m;
  t.cue_dots.clear();
  t.cue_dot_diameter_m = t.dot_diameter_m;
  t.margin_m = 0.02;
  return t;
}

vision::CircleGrid circle_grid_of(const DotTarget& target) {
  vision::CircleGrid grid;
  grid.rows = target.rows;
  grid.cols = target.cols;
  grid.pitch_m = target.pitch_m;
  grid.diameter_m = target.dot_diameter_m;
  return grid;
}

camera::Intrinsicsd random_vga_camera(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0, 1);
  camera::Intrinsicsd c;
  c.px = 750 + 100 * unit(rng);
  c.py = c.px * (0.995 + 0.01 * unit(rng));
  c.u0 = 320 + 20 * (unit(rng) - 0.5);
  c.v0 = 240 + 20 * (unit(rng) - 0.5);
  c.kud = -0.12 + 0.16 * unit(rng);
  c.kdu = 0;
  return c;
}

Rigid3d draw_board_pose(std::mt19937_64& rng, const camera::Intrinsicsd& cam,
                        const std::vector<Eigen::Vector3d>& outline,
                        const Eigen::Vector3d& centre_in_board, double tilt, unsigned width,
                        unsigned height) {
  std::uniform_real_distribution<double> unit(0, 1);
  const double margin = 12.0 * width / 640.0;
  const double span_u = 0.375 * width, span_v = height / 3.0;
  for (int attempt = 0;; ++attempt) {
    const double phi = 2 * M_PI * unit(rng);
    const double spin = (unit(rng) - 0.5) * 0.6;
    const Eigen::Vector3d axis(std::cos(phi), std::sin(phi), 0);
    const Eigen::Matrix3d r = Eigen::AngleAxisd(tilt, axis).toRotationMatrix() *
                              Eigen::AngleAxisd(spin, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const double z = 0.42 + 0.12 * unit(rng);
    const double u = cam.u0 + (unit(rng) - 0.5) * span_u, v = cam.v0 + (unit(rng) - 0.5) * span_v;
    const Eigen::Vector3d at((u - cam.u0) / cam.px * z, (v - cam.v0) / cam.py * z, z);
    const Rigid3d cam_from_board = make_rigid<double>(r, at - r * centre_in_board);
    bool inside = true;
    for (const Eigen::Vector3d& p : outline) {
      const Eigen::Vector3d pc = cam_from_board * p;
      if (!(pc.z() > 0)) {
        inside = false;
        break;
      }
      const Eigen::Vector2d uv = cam.project(pc);
      if (uv.x() < margin || uv.y() < margin || uv.x() > width - 1 - margin ||
          uv.y() > height - 1 - margin)
        inside = false;
    }
    if (inside || attempt > 200) return cam_from_board;
  }
}

std::vector<size_t> nearest_labels(const std::vector<Eigen::Vector2d>& found,
                                   const std::vector<Eigen::Vector2d>& truth_px) {
  std::vector<size_t> out;
  out.reserve(found.size());
  for (const Eigen::Vector2d& m : found) {
    size_t best = 0;
    for (size_t l = 1; l < truth_px.size(); ++l)
      if ((truth_px[l] - m).squaredNorm() < (truth_px[best] - m).squaredNorm()) best = l;
    out.push_back(best);
  }
  return out;
}

}  // namespace omni::testkit
