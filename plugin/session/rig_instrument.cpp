// The real instrument: a stage (drivers' open_stage), a camera source, the vision (detect + pose
// with covariance) and the measurement (p_R = M1·M2·T_CW·q_W with Σ_p; MATH.md "Measured point").
//
// Until those parts are in the build this reports precisely which are missing, as a
// NotAvailableError, so that a host gets a readable status rather than a crash.
#include <sstream>

#include "plugin/session/session.hpp"

namespace omni {

std::unique_ptr<Instrument> make_rig_instrument(const SessionConfig& config) {
  std::ostringstream msg;
  msg << config.path << ": the \"rig\" instrument (stage \"" << config.stage << "\", camera \""
      << config.camera << "\") is not available in this build: it needs drivers/ open_stage, a "
      << "camera source, core/vision pose with covariance and core/measure; use "
         "\"instrument\": \"fake\" to test a host";
  throw NotAvailableError(msg.str());
}

}  // namespace omni
