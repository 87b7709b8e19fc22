#include "tests/bench/intrinsics/cramer_rao.hpp"

#include <cmath>

namespace omni::bench {

std::vector<Eigen::Matrix2d> centre_information(const camera::Intrinsicsd& cam, unsigned width,
                                                unsigned height,
                                                const std::vector<sim::PlanarObject>& scene,
                                                const sim::ImageFormation& formation,
                                                const Rigid3d& cam_from_target,
                                                const DotTarget& target,
                                                const std::vector<Eigen::Vector2d>& true_px) {
  const double var = formation.noise_sigma_grey * formation.noise_sigma_grey + 1.0 / 12.0;
  sim::ImageFormation clean = formation;
  clean.noise_sigma_grey = 0;
  constexpr double kShiftPx = 0.1;
  auto shifted = [&](double du, double dv) {
    camera::Intrinsicsd c = cam;
    c.u0 += du;
    c.v0 += dv;
    return sim::render(c, width, height, scene, clean, 0);
  };
  const auto u_plus = shifted(kShiftPx, 0), u_minus = shifted(-kShiftPx, 0);
  const auto v_plus = shifted(0, kShiftPx), v_minus = shifted(0, -kShiftPx);
  std::vector<double> reach(true_px.size(), 0);
  for (size_t k = 0; k < true_px.size(); ++k) {
    const Eigen::Vector3d c =
        target.dot_in_target(static_cast<int>(k) / target.cols, static_cast<int>(k) % target.cols);
    for (int a = 0; a < 16; ++a) {
      const double t = 2 * M_PI * a / 16;
      const Eigen::Vector3d rim =
          c + 0.5 * target.dot_diameter_m * Eigen::Vector3d(std::cos(t), std::sin(t), 0);
      reach[k] = std::max(
          reach[k], (cam.project(Eigen::Vector3d(cam_from_target * rim)) - true_px[k]).norm());
    }
    reach[k] += 4;
  }
  std::vector<Eigen::Matrix2d> info(true_px.size(), Eigen::Matrix2d::Zero());
  for (unsigned v = 0; v < height; ++v)
    for (unsigned u = 0; u < width; ++u) {
      const Eigen::Vector2d g((static_cast<double>(u_plus[v][u]) - u_minus[v][u]) / (2 * kShiftPx),
                              (static_cast<double>(v_plus[v][u]) - v_minus[v][u]) / (2 * kShiftPx));
      if (g.squaredNorm() == 0) continue;
      size_t best = 0;
      double best_d = 1e30;
      for (size_t k = 0; k < true_px.size(); ++k) {
        const double d = (true_px[k] - Eigen::Vector2d(u, v)).norm();
        if (d < best_d) {
          best_d = d;
          best = k;
        }
      }
      if (best_d <= reach[best]) info[best] += g * g.transpose() / var;
    }
  return info;
}

Eigen::Matrix<double, 5, 5> crb_intrinsics(const camera::Intrinsicsd& cam,
                                           const std::vector<Rigid3d>& poses,
                                           const std::vector<std::vector<Eigen::Vector3d>>& points,
                                           const std::vector<std::vector<Eigen::Matrix2d>>& info) {
  const int n = 5 + 6 * static_cast<int>(poses.size());
  Eigen::MatrixXd normal = Eigen::MatrixXd::Zero(n, n);
  for (size_t v = 0; v < poses.size(); ++v) {
    for (size_t k = 0; k < points[v].size(); ++k) {
      const Eigen::Vector3d pc = poses[v] * points[v][k];
      Eigen::Matrix<double, 2, 3> d_p;
      cam.project(pc, &d_p);
      Eigen::Matrix3d skew;
      skew << 0, -pc.z(), pc.y(), pc.z(), 0, -pc.x(), -pc.y(), pc.x(), 0;
      Eigen::MatrixXd j = Eigen::MatrixXd::Zero(2, n);
      j.leftCols<5>() = cam.project_jacobian_parameters(pc);
      j.block<2, 3>(0, 5 + 6 * static_cast<int>(v)) = -d_p * skew;
      j.block<2, 3>(0, 8 + 6 * static_cast<int>(v)) = d_p;
      normal += j.transpose() * info[v][k] * j;
    }
  }
  return normal.inverse().topLeftCorner<5, 5>();
}

}  // namespace omni::bench
