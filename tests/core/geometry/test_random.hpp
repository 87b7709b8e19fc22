// Deterministic random draws shared by the geometry and kinematics tests.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <random>

namespace omni::test {

inline std::mt19937& rng() {
  static std::mt19937 gen(20240317u);
  return gen;
}

inline double uniform(double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng());
}

inline double gauss(double sigma) { return std::normal_distribution<double>(0.0, sigma)(rng()); }

inline Eigen::Vector3d gauss3(double sigma) {
  return Eigen::Vector3d(gauss(sigma), gauss(sigma), gauss(sigma));
}

inline Eigen::Vector2d gauss2(double sigma) { return Eigen::Vector2d(gauss(sigma), gauss(sigma)); }

inline Eigen::Vector3d random_unit() {
  Eigen::Vector3d v;
  do {
    v = gauss3(1.0);
  } while (v.norm() < 1e-3);
  return v.normalized();
}

constexpr double kPi = 3.14159265358979323846;
inline double deg(double d) { return d * kPi / 180.0; }

}  // namespace omni::test
