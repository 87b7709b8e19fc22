#include "drivers/sim/rig_stage_options.hpp"

#include <algorithm>
#include <cmath>

#include "core/sim/rig.hpp"

namespace omni::drivers {
namespace {

/// The rig's limits are true angles; the stage limits its encoder readings. Unlimited rigs
/// (±1e9 rad) stay unlimited.
AxisLimits reading_limits(double true_min, double true_max, const EncoderModel& encoder) {
  constexpr double kUnlimited = 1e6;
  AxisLimits out;
  out.min_rad = std::abs(true_min) > kUnlimited ? true_min : encoder.reading_from_true(true_min);
  out.max_rad = std::abs(true_max) > kUnlimited ? true_max : encoder.reading_from_true(true_max);
  return out;
}

}  // namespace

SimStageOptions sim_options_from_rig(const std::string& rig_path, SimStageOptions base) {
  const sim::Rig rig = sim::load_rig(rig_path);
  SimStageOptions out = base.with_model(rig.stage);
  out.pan.travel = reading_limits(rig.limits.pan_min, rig.limits.pan_max, rig.stage.encoder1);
  out.tilt.travel = reading_limits(rig.limits.tilt_min, rig.limits.tilt_max, rig.stage.encoder2);
  out.pan.noise_sigma_rad = rig.pan_noise.sigma_rad;
  out.tilt.noise_sigma_rad = rig.tilt_noise.sigma_rad;
  // A rig without quantisation (resolution 0) gets a quantum far below any noise.
  out.pan.quantum_rad = rig.pan_noise.resolution_rad > 0 ? rig.pan_noise.resolution_rad : 1e-12;
  out.tilt.quantum_rad = rig.tilt_noise.resolution_rad > 0 ? rig.tilt_noise.resolution_rad : 1e-12;
  out.seed = rig.seed;
  out.check();
  return out;
}

}  // namespace omni::drivers
