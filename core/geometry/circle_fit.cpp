#include "core/geometry/circle_fit.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <sstream>

#include "core/common/error.hpp"
#include "core/geometry/fit_checks.hpp"
#include "core/geometry/plane_fit.hpp"

namespace omni {
namespace {

double geometric_rms(const std::vector<Eigen::Vector2d>& pts, const Eigen::Vector2d& c, double r) {
  double ss = 0;
  for (const auto& p : pts) ss += std::pow((p - c).norm() - r, 2);
  return std::sqrt(ss / static_cast<double>(pts.size()));
}

// Mean and scale of the points, and a collinearity check (both principal spreads non-zero).
void centre_and_check(const std::vector<Eigen::Vector2d>& pts, const char* who,
                      Eigen::Vector2d* mean, double* scale) {
  detail::require_points(pts, 3, who);
  Eigen::Vector2d m = Eigen::Vector2d::Zero();
  for (const auto& p : pts) m += p;
  m /= static_cast<double>(pts.size());
  Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
  for (const auto& p : pts) scatter += (p - m) * (p - m).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(scatter);
  const Eigen::Vector2d ev = eig.eigenvalues();  // ascending
  if (!(ev[1] > 0) || !(ev[0] > 1e-14 * ev[1])) {
    std::ostringstream msg;
    msg << who << ": the " << pts.size()
        << " points are collinear or coincident (scatter eigenvalues " << ev.transpose()
        << "), no unique circle";
    throw InvalidArgument(msg.str());
  }
  *mean = m;
  *scale = std::sqrt(ev[1] / static_cast<double>(pts.size()));
}

}  // namespace

Circle2 fit_circle_kasa(const std::vector<Eigen::Vector2d>& pts) {
  Eigen::Vector2d mean;
  double scale = 1;
  centre_and_check(pts, "fit_circle_kasa", &mean, &scale);
  // In centred, scaled coordinates q: minimise Σ (q² + D·qx + E·qy + F)², then
  // c = −(D, E)/2, r² = (D² + E²)/4 − F. Equivalent to the seed's eq. (9)-(10).
  const Eigen::Index n = static_cast<Eigen::Index>(pts.size());
  Eigen::MatrixXd a(n, 3);
  Eigen::VectorXd b(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector2d q = (pts[static_cast<size_t>(i)] - mean) / scale;
    a.row(i) << q.x(), q.y(), 1.0;
    b[i] = -q.squaredNorm();
  }
  const Eigen::Vector3d def = a.colPivHouseholderQr().solve(b);
  const Eigen::Vector2d c_scaled(-def[0] / 2, -def[1] / 2);
  const double r2 = c_scaled.squaredNorm() - def[2];
  if (!std::isfinite(r2) || !(r2 > 0) || !c_scaled.allFinite()) {
    throw InvalidArgument("fit_circle_kasa: degenerate point set (no finite circle fits)");
  }
  Circle2 out;
  out.center = mean + scale * c_scaled;
  out.radius = scale * std::sqrt(r2);
  out.rms = geometric_rms(pts, out.center, out.radius);
  return out;
}

Circle2 fit_circle_geometric(const std::vector<Eigen::Vector2d>& pts, const Circle2* initial) {
  Eigen::Vector2d mean;
  double scale = 1;
  centre_and_check(pts, "fit_circle_geometric", &mean, &scale);
  Circle2 start;
  if (initial != nullptr) {
    if (!initial->center.allFinite() || !std::isfinite(initial->radius) || !(initial->radius > 0)) {
      std::ostringstream msg;
      msg << "fit_circle_geometric: invalid initial circle (centre " << initial->center.transpose()
          << ", radius " << initial->radius << ")";
      throw InvalidArgument(msg.str());
    }
    start = *initial;
  } else {
    start = fit_circle_kasa(pts);
  }
  // Levenberg–Marquardt on x = (cx, cy, r) in centred, scaled coordinates.
  Eigen::Vector3d x((start.center.x() - mean.x()) / scale, (start.center.y() - mean.y()) / scale,
                    start.radius / scale);
  std::vector<Eigen::Vector2d> q(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) q[i] = (pts[i] - mean) / scale;

  auto cost = [&q](const Eigen::Vector3d& xc) {
    double ss = 0;
    for (const auto& p : q) ss += std::pow((p - xc.head<2>()).norm() - xc[2], 2);
    return ss;
  };
  double lambda = 1e-3;
  double current = cost(x);
  for (int it = 0; it < 200; ++it) {
    Eigen::Matrix3d jtj = Eigen::Matrix3d::Zero();
    Eigen::Vector3d jtr = Eigen::Vector3d::Zero();
    for (const auto& p : q) {
      const Eigen::Vector2d d = p - x.head<2>();
      const double dist = d.norm();
      if (!(dist > 0)) continue;  // a point at the centre has no gradient direction
      const Eigen::Vector3d j(-d.x() / dist, -d.y() / dist, -1.0);
      const double r = dist - x[2];
      jtj += j * j.transpose();
      jtr += j * r;
    }
    bool improved = false;
    Eigen::Vector3d step = Eigen::Vector3d::Zero();
    for (int tries = 0; tries < 30 && !improved; ++tries) {
      Eigen::Matrix3d lhs = jtj;
      lhs.diagonal() *= (1.0 + lambda);
      step = lhs.ldlt().solve(-jtr);
      const Eigen::Vector3d trial = x + step;
      const double c = cost(trial);
      if (std::isfinite(c) && c <= current) {
        x = trial;
        current = c;
        lambda = std::max(lambda / 10, 1e-12);
        improved = true;
      } else {
        lambda *= 10;
      }
    }
    if (!improved || step.norm() < 1e-15 * (1.0 + x.norm())) break;
  }
  if (!x.allFinite() || !(x[2] > 0)) {
    throw InvalidArgument("fit_circle_geometric: the fit diverged (points nearly collinear?)");
  }
  Circle2 out;
  out.center = mean + scale * x.head<2>();
  out.radius = scale * x[2];
  out.rms = geometric_rms(pts, out.center, out.radius);
  return out;
}

Circle3 fit_circle_3d(const std::vector<Eigen::Vector3d>& pts, CircleMethod method) {
  const Plane plane = fit_plane_pca(pts);
  // In-plane orthonormal basis (u, v) with u × v = normal.
  const Eigen::Vector3d helper =
      std::abs(plane.normal.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d u = plane.normal.cross(helper).normalized();
  const Eigen::Vector3d v = plane.normal.cross(u);
  std::vector<Eigen::Vector2d> flat(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) {
    const Eigen::Vector3d d = pts[i] - plane.centroid;
    flat[i] = Eigen::Vector2d(d.dot(u), d.dot(v));
  }
  const Circle2 c2 =
      method == CircleMethod::Kasa ? fit_circle_kasa(flat) : fit_circle_geometric(flat);
  Circle3 out;
  out.center = plane.centroid + c2.center.x() * u + c2.center.y() * v;
  out.normal = plane.normal;
  out.radius = c2.radius;
  double ss = 0;
  for (const auto& p : pts) {
    const Eigen::Vector3d d = p - out.center;
    const double axial = d.dot(out.normal);
    const double radial = (d - axial * out.normal).norm() - out.radius;
    ss += axial * axial + radial * radial;
  }
  out.rms_m = std::sqrt(ss / static_cast<double>(pts.size()));
  return out;
}

}  // namespace omni
