// Sub-pixel dot centre refinement (see centre_refine.hpp).
#include "core/vision/centre_refine.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <cmath>

namespace omni::vision {

RefinedDot refine_dot(const vpImage<unsigned char>& image, const Eigen::Vector2d& centre_px,
                      const Eigen::Matrix2d& cov_px2, const RefineOptions& opt) {
  RefinedDot out;
  Eigen::Vector2d c = centre_px;
  Eigen::Matrix2d cov = cov_px2;
  const int W = static_cast<int>(image.getWidth());
  const int H = static_cast<int>(image.getHeight());
  for (int iter = 0; iter < std::max(1, opt.iterations); ++iter) {
    if (!(cov.determinant() > 1e-6)) return out;
    // Ellipse boundary of a filled ellipse: Mahalanobis distance 2 w.r.t. its moments.
    // Scaled ellipses s·E plus a margin m: pixel p is inside if its distance along the ray from
    // c, in units of the boundary, is below s + m/ρ (ρ: boundary radius along that ray).
    const Eigen::Matrix2d info = cov.inverse();
    const double major = 2.0 * std::sqrt(cov.eigenvalues().real().maxCoeff());
    const double reach = opt.ring_outer * major + opt.margin_px + 1;
    const int u0 = static_cast<int>(std::floor(c.x() - reach));
    const int u1 = static_cast<int>(std::ceil(c.x() + reach));
    const int v0 = static_cast<int>(std::floor(c.y() - reach));
    const int v1 = static_cast<int>(std::ceil(c.y() + reach));
    if (u0 < 0 || v0 < 0 || u1 >= W || v1 >= H) return out;
    // Pass 1: background plane over the ring, dark level over the core.
    Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
    Eigen::Vector3d atb = Eigen::Vector3d::Zero();
    double dark_sum = 0, dark_n = 0, ring_n = 0, ring_s2 = 0;
    for (int v = v0; v <= v1; ++v) {
      const unsigned char* row = image[static_cast<unsigned>(v)];
      for (int u = u0; u <= u1; ++u) {
        const Eigen::Vector2d d(u - c.x(), v - c.y());
        const double m = 0.5 * std::sqrt(d.dot(info * d));  // 1 on the dot's boundary
        const double r = d.norm();
        const double rho = m > 1e-9 ? r / m : 0.0;  // boundary radius along this ray [px]
        const double mm = rho > 0 ? opt.margin_px / rho : 0.0;
        const double g = row[u];
        if (m <= opt.core_scale) {
          dark_sum += g;
          dark_n += 1;
        } else if (m >= opt.ring_inner + mm && m <= opt.ring_outer + mm) {
          const Eigen::Vector3d a(1.0, d.x(), d.y());
          ata += a * a.transpose();
          atb += a * g;
          ring_n += 1;
          ring_s2 += g * g;
        }
      }
    }
    if (dark_n < 1 || ring_n < 12) return out;
    const Eigen::Vector3d plane = ata.ldlt().solve(atb);
    const double dark = dark_sum / dark_n;
    const double contrast = plane(0) - dark;
    if (!(contrast >= opt.min_contrast)) return out;
    // rms of the ring about the plane: Σg² − planeᵀ·atb over n.
    out.background_rms = std::sqrt(std::max(0.0, (ring_s2 - plane.dot(atb)) / ring_n));
    // Pass 2: weighted moments over the window.
    double sw = 0, su = 0, sv = 0, suu = 0, suv = 0, svv = 0;
    for (int v = v0; v <= v1; ++v) {
      const unsigned char* row = image[static_cast<unsigned>(v)];
      for (int u = u0; u <= u1; ++u) {
        const Eigen::Vector2d d(u - c.x(), v - c.y());
        const double m = 0.5 * std::sqrt(d.dot(info * d));
        const double r = d.norm();
        const double rho = m > 1e-9 ? r / m : 0.0;
        const double mm = rho > 0 ? opt.margin_px / rho : 0.0;
        if (m > opt.inner_scale + mm) continue;
        const double bg = plane(0) + plane(1) * d.x() + plane(2) * d.y();
        const double w = (bg - row[u]) / (bg - dark);
        sw += w;
        su += w * d.x();
        sv += w * d.y();
        suu += w * d.x() * d.x();
        suv += w * d.x() * d.y();
        svv += w * d.y() * d.y();
      }
    }
    if (!(sw > 1.0)) return out;
    const double mu = su / sw, mv = sv / sw;
    c += Eigen::Vector2d(mu, mv);
    Eigen::Matrix2d new_cov;
    new_cov << suu / sw - mu * mu, suv / sw - mu * mv, suv / sw - mu * mv, svv / sw - mv * mv;
    // Keep the seed's shape if the moments degenerate (noise on a tiny dot).
    if (new_cov.determinant() > 0.25 * cov.determinant()) cov = new_cov;
    out.area_px = sw;
    out.contrast = contrast;
  }
  out.centre_px = c;
  out.cov_px2 = cov;
  out.ok = true;
  return out;
}

}  // namespace omni::vision
