// Shared by the driver tests: the simulated stage they run, quiet unless asked.
#pragma once

#include "drivers/sim/sim_stage.hpp"

namespace omni::drivers::testing {

/// A stage with no repeatability noise (exact arithmetic in the checks) unless `noisy`.
inline SimStageOptions stage_options(bool noisy) {
  SimStageOptions o;
  if (!noisy) o.pan.noise_sigma_rad = o.tilt.noise_sigma_rad = 0;
  return o;
}

}  // namespace omni::drivers::testing
