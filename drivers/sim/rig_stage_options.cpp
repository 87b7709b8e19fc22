#include "drivers/sim/rig_stage_options.hpp"

#include "core/kinematics/angle_limits.hpp"
#include "core/sim/rig.hpp"

namespace omni::drivers {

SimStageOptions sim_options_from_rig(const std::string& rig_path, SimStageOptions base) {
  const sim::Rig rig = sim::load_rig(rig_path);
  SimStageOptions out = base.with_model(rig.stage);
  // The rig's limits are true angles; the stage limits its encoder readings.
  out.pan.travel = reading_interval(rig.limits.pan, rig.stage.encoder1);
  out.tilt.travel = reading_interval(rig.limits.tilt, rig.stage.encoder2);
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
