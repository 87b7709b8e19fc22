// Uses the installed omnimeter headers and omni::core: builds a two-axis model from the seed's
// parameters, carries a camera-frame point to the reference frame, aims back at it and checks the
// round trip. Prints "omni_consumer: ok" and exits 0 on success.
#include <cmath>
#include <cstdio>

#include "core/kinematics/two_axis_model.hpp"

int main() {
  omni::SeedAxisParameters seed;
  seed.n1 = Eigen::Vector3d(0.01, -1.0, 0.005);  // pan ≈ camera −y
  seed.o1 = Eigen::Vector3d(0.06, 0.0, -0.05);
  seed.n2 = Eigen::Vector3d(1.0, 0.004, 0.0);  // tilt ≈ camera x
  seed.o2 = Eigen::Vector3d(0.0, 0.04, -0.05);
  const omni::TwoAxisModel model = omni::TwoAxisModel::from_seed(seed);

  const double pan = 2.5, tilt = 0.3;
  const Eigen::Vector3d ray(0, 0, 1);
  const Eigen::Vector3d p_in_ref = model.ref_from_cam(pan, tilt) * Eigen::Vector3d(0, 0, 2.0);
  const auto aim = model.aim(p_in_ref, ray, pan + 0.1, tilt);
  if (!aim || std::abs(aim->pan_rad - pan) > 1e-9 || std::abs(aim->tilt_rad - tilt) > 1e-9) {
    std::printf("omni_consumer: aim round trip failed\n");
    return 1;
  }
  std::printf("omni_consumer: ok (p_in_ref = %.6f %.6f %.6f m, aim %.9f %.9f rad)\n", p_in_ref.x(),
              p_in_ref.y(), p_in_ref.z(), aim->pan_rad, aim->tilt_rad);
  return 0;
}
