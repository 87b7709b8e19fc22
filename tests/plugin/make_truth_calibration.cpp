// Writes the "truth" calibration of a simulated rig: the rig's true axes and encoder models with a
// zero parameter covariance, labelled as such in its provenance. It is what
// share/sessions/paper-2024-truth-calibration.json was made with, so that the simulated session
// measures out of the box before a calibration run has been committed; a real session uses a
// calibration estimated from images (core/calibration).
//
//   make_truth_calibration <rig.json> <out.json>
#include <iostream>

#include "core/calibration/calibration_file.hpp"
#include "core/sim/rig.hpp"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: make_truth_calibration <rig.json> <out.json>\n";
    return 2;
  }
  try {
    const omni::sim::Rig rig = omni::sim::load_rig(argv[1]);
    omni::Calibration cal;
    cal.model = rig.stage;
    cal.pan_repeatability_rad = rig.pan_noise.sigma_rad;
    cal.tilt_repeatability_rad = rig.tilt_noise.sigma_rad;
    cal.provenance.software_version = omni::software_version();
    cal.provenance.method = "truth";
    cal.provenance.date_utc = omni::utc_now_iso8601();
    cal.provenance.inputs = {argv[1]};
    cal.provenance.notes = "the TRUE stage of rig " + rig.name +
                           " with zero covariance: for the simulated session only, not an "
                           "estimate";
    omni::write_calibration(argv[2], cal);
  } catch (const std::exception& e) {
    std::cerr << "make_truth_calibration: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
