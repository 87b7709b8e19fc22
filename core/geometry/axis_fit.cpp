#include "core/geometry/axis_fit.hpp"

#include <ceres/ceres.h>

#include <cmath>
#include <sstream>

#include "core/common/error.hpp"
#include "core/geometry/axis_line_manifold.hpp"
#include "core/geometry/circle_fit.hpp"
#include "core/geometry/fit_checks.hpp"

namespace omni {
namespace {

// Residual (ρ, ζ) of one point against circle (r, h) about the line block (n, o) (see header).
struct PointOnCircleCost {
  explicit PointOnCircleCost(const Eigen::Vector3d& p) : p_(p) {}
  template <typename T>
  bool operator()(const T* line, const T* radius, const T* height, T* residual) const {
    using std::sqrt;
    const Vec3<T> n(line[0], line[1], line[2]);
    const Vec3<T> o(line[3], line[4], line[5]);
    const Vec3<T> d = p_.cast<T>() - o;
    const T axial = d.dot(n);
    const Vec3<T> radial_vec = d - n * axial;
    const T radial2 = radial_vec.squaredNorm();
    // sqrt has an infinite derivative at 0: a point exactly on the axis contributes only |r|.
    const T radial = radial2 > T(1e-30) ? sqrt(radial2) : T(0);
    residual[0] = radial - radius[0];
    residual[1] = axial - height[0];
    return true;
  }
  Eigen::Vector3d p_;
};

AxisLine seed_style_start(const std::vector<std::vector<Eigen::Vector3d>>& trajectories) {
  Eigen::Vector3d normal_sum = Eigen::Vector3d::Zero();
  std::vector<Circle3> circles;
  circles.reserve(trajectories.size());
  for (const auto& t : trajectories) {
    circles.push_back(fit_circle_3d(t, CircleMethod::Kasa));
    // Weight by point count; orientation already follows the order of the points.
    normal_sum += circles.back().normal * static_cast<double>(t.size());
  }
  if (!(normal_sum.norm() > 0)) {
    throw InvalidArgument(
        "fit_axis_to_trajectories: trajectories turn in opposite directions (normals cancel)");
  }
  const Eigen::Vector3d n = normal_sum.normalized();
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& c : circles) mean += c.center;
  mean /= static_cast<double>(circles.size());
  return AxisLine::make(n, mean);
}

}  // namespace

AxisFit fit_axis_to_trajectories(const std::vector<std::vector<Eigen::Vector3d>>& trajectories,
                                 const AxisLine* initial) {
  if (trajectories.empty()) {
    throw InvalidArgument("fit_axis_to_trajectories: no trajectories");
  }
  for (size_t j = 0; j < trajectories.size(); ++j) {
    std::ostringstream who;
    who << "fit_axis_to_trajectories: trajectory " << j;
    detail::require_points(trajectories[j], 3, who.str());
  }
  AxisLine start;
  if (initial != nullptr) {
    start = AxisLine::make(initial->direction, initial->point);
    // Orientation follows the data, as without an initial line.
    const AxisLine data_start = seed_style_start(trajectories);
    if (data_start.direction.dot(start.direction) < 0) {
      start = AxisLine::make(-start.direction, start.point);
    }
  } else {
    start = seed_style_start(trajectories);
  }

  std::array<double, kAxisLineParameters> line = pack_axis_line(start);
  std::vector<double> radius(trajectories.size()), height(trajectories.size());
  for (size_t j = 0; j < trajectories.size(); ++j) {
    double rs = 0, hs = 0;
    for (const auto& p : trajectories[j]) {
      const Eigen::Vector3d d = p - start.point;
      const double h = d.dot(start.direction);
      hs += h;
      rs += (d - start.direction * h).norm();
    }
    radius[j] = rs / static_cast<double>(trajectories[j].size());
    height[j] = hs / static_cast<double>(trajectories[j].size());
  }

  ceres::Problem::Options problem_options;
  problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  AxisLineManifold manifold;
  problem.AddParameterBlock(line.data(), kAxisLineParameters, &manifold);
  for (size_t j = 0; j < trajectories.size(); ++j) {
    for (const auto& p : trajectories[j]) {
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<PointOnCircleCost, 2, kAxisLineParameters, 1, 1>(
              new PointOnCircleCost(p)),
          nullptr, line.data(), &radius[j], &height[j]);
    }
  }
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_SCHUR;
  options.max_num_iterations = 100;
  options.function_tolerance = 1e-14;
  options.gradient_tolerance = 1e-14;
  options.parameter_tolerance = 1e-14;
  options.num_threads = 1;
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);

  AxisFit out;
  try {
    out.axis = unpack_axis_line(line.data());
  } catch (const InvalidArgument& e) {
    throw CalibrationError(std::string("fit_axis_to_trajectories: solver produced no line: ") +
                           e.what());
  }
  if (!summary.IsSolutionUsable()) {
    throw CalibrationError("fit_axis_to_trajectories: solver failed: " + summary.message);
  }
  // Heights relative to the canonical point (unpack may have moved the point along the line).
  const double shift =
      (out.axis.point - Eigen::Vector3d(line[3], line[4], line[5])).dot(out.axis.direction);
  double ss = 0;
  size_t count = 0;
  for (size_t j = 0; j < trajectories.size(); ++j) {
    out.radii_m.push_back(std::abs(radius[j]));
    out.heights_m.push_back(height[j] - shift);
    for (const auto& p : trajectories[j]) {
      const Eigen::Vector3d d = p - out.axis.point;
      const double axial = d.dot(out.axis.direction) - out.heights_m.back();
      const double radial =
          (d - out.axis.direction * d.dot(out.axis.direction)).norm() - out.radii_m.back();
      ss += axial * axial + radial * radial;
      ++count;
    }
  }
  out.rms_m = std::sqrt(ss / static_cast<double>(count));
  out.iterations = static_cast<int>(summary.iterations.size());
  return out;
}

}  // namespace omni
