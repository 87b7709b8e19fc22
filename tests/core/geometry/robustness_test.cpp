// Awkward inputs never crash, hang or return garbage silently: every fit either returns finite
// values or throws an omni::Error (any other exception fails the test).
#include <catch2/catch.hpp>

#include "core/common/error.hpp"
#include "core/geometry/axis_fit.hpp"
#include "core/geometry/circle_fit.hpp"
#include "core/geometry/plane_fit.hpp"
#include "tests/core/geometry/test_random.hpp"

using omni::test::uniform;

namespace {

// A few points, often with duplicates, near-collinear runs, tiny or huge scales.
std::vector<Eigen::Vector3d> awkward_points() {
  const int n = static_cast<int>(uniform(3, 9));
  const double scale = std::pow(10.0, uniform(-9, 9));
  const Eigen::Vector3d dir = omni::test::random_unit();
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < n; ++i) {
    const double kind = uniform(0, 1);
    if (kind < 0.2 && !pts.empty()) {
      pts.push_back(pts.back());  // duplicate
    } else if (kind < 0.5) {
      pts.push_back(scale * (dir * uniform(-1, 1) + omni::test::gauss3(1e-12)));  // near a line
    } else {
      pts.push_back(scale * omni::test::gauss3(1.0));
    }
  }
  return pts;
}

template <typename F>
void finite_or_typed_error(F&& f) {
  try {
    const bool finite = f();  // outside CHECK, which would swallow the exception
    CHECK(finite);
  } catch (const omni::Error&) {
    SUCCEED();
  }
}

}  // namespace

TEST_CASE("fits on awkward point sets: finite result or a typed error", "[robustness]") {
  for (int trial = 0; trial < 300; ++trial) {
    const auto pts = awkward_points();
    finite_or_typed_error([&] {
      const omni::Plane p = omni::fit_plane_pca(pts);
      return p.normal.allFinite() && p.centroid.allFinite() && std::isfinite(p.rms_m);
    });
    for (auto method : {omni::CircleMethod::Kasa, omni::CircleMethod::Geometric}) {
      finite_or_typed_error([&] {
        const omni::Circle3 c = omni::fit_circle_3d(pts, method);
        return c.center.allFinite() && c.normal.allFinite() && std::isfinite(c.radius);
      });
    }
    std::vector<Eigen::Vector2d> flat;
    for (const auto& p : pts) flat.push_back(p.head<2>());
    finite_or_typed_error([&] {
      const omni::Circle2 c = omni::fit_circle_geometric(flat);
      return c.center.allFinite() && std::isfinite(c.radius) && c.radius > 0;
    });
    if (trial % 10 == 0) {
      finite_or_typed_error([&] {
        const omni::AxisFit f = omni::fit_axis_to_trajectories({pts, awkward_points()});
        return f.axis.direction.allFinite() && f.axis.point.allFinite() && std::isfinite(f.rms_m);
      });
    }
  }
}
