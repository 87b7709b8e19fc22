#include "core/calibration/projection.hpp"

#include <cmath>
#include <sstream>

#include "core/common/error.hpp"

namespace omni {

void PinholeKud::validate() const {
  const double all[] = {px, py, u0, v0, kud, kdu};
  for (double v : all) {
    if (!std::isfinite(v)) throw InvalidArgument("PinholeKud: non-finite intrinsic parameter");
  }
  if (!(px > 0) || !(py > 0)) {
    std::ostringstream msg;
    msg << "PinholeKud: focal lengths must be positive, got px=" << px << " py=" << py;
    throw InvalidArgument(msg.str());
  }
}

double PinholeKud::fitted_kdu(double max_radius_px) const {
  // ViSP: x_u = x_d·(1 + kdu·r_d²) with x_d = (u − u0)/px. Sample distorted points on a polar grid
  // and solve the 1-parameter linear least squares for kdu.
  double num = 0, den = 0;
  for (int i = 1; i <= 40; ++i) {
    const double r_px = max_radius_px * i / 40.0;
    for (int a = 0; a < 16; ++a) {
      const double phi = a * M_PI / 8.0;
      const Eigen::Vector2d pix(u0 + r_px * std::cos(phi), v0 + r_px * std::sin(phi));
      const Eigen::Vector2d xu = normalized_from_pixel(*this, pix);
      const Eigen::Vector2d xd((pix.x() - u0) / px, (pix.y() - v0) / py);
      const double rd2 = xd.squaredNorm();
      // residual: xu − xd − kdu·xd·rd²
      for (int c = 0; c < 2; ++c) {
        const double a_c = xd[c] * rd2;
        num += a_c * (xu[c] - xd[c]);
        den += a_c * a_c;
      }
    }
  }
  return den > 0 ? num / den : 0.0;
}

Eigen::Vector2d normalized_from_pixel(const PinholeKud& cam, const Eigen::Vector2d& pixel) {
  const Eigen::Vector2d xd((pixel.x() - cam.u0) / cam.px, (pixel.y() - cam.v0) / cam.py);
  Eigen::Vector2d x = xd;
  for (int it = 0; it < 50; ++it) {
    const Eigen::Vector2d next = xd / (1.0 + cam.kud * x.squaredNorm());
    if ((next - x).norm() < 1e-15) {
      x = next;
      break;
    }
    x = next;
  }
  return x;
}

}  // namespace omni
