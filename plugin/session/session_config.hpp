// The session configuration file (format "omnimeter.session", version 1; docs/plugin.md
// "Session configuration"): which instrument, camera source, stage, calibration, target and output
// frame a session uses.
//
//   {"format": "omnimeter.session", "version": 1,
//    "instrument": "rig",                       // "rig" (stage + camera + vision) or "fake"
//    "sim_target": "static0",                   // sim camera only: the rig target measured
//    "camera": "sim",                           // camera source URI
//    "stage": "sim:",                           // stage URI (drivers' open_stage)
//    "rig": "../rigs/paper-2024.json",          // optional: the simulated rig
//    "calibration": "../calibrations/paper-2024.json",
//    "target": "../targets/paper-7x7.json",
//    "output_frame": {"name": "ref"}}           // or a user frame, see UserFrame
//
// Relative paths are resolved against the folder of the configuration file. Every error is a
// FormatError naming the file and the field.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>

#include "core/geometry/rigid.hpp"

namespace omni {

/// Parameters of the scripted fake instrument ("instrument": "fake"): an ideal stage with
/// intersecting perpendicular axes at the origin of R, a target fixed at a known point. It exists
/// so that every face can be tested before (and independently of) the real pipeline.
struct FakeInstrumentConfig {
  Eigen::Vector3d target_in_ref_m{0.0, 0.0, 2.0};  ///< "target_in_ref_mm"
  double half_fov_rad = 0.17;                      ///< "half_fov_deg": target seen within this cone
  double sigma_m = 20e-6;                          ///< "sigma_mm": isotropic noise of a point
  unsigned seed = 1;                               ///< "seed"
  double pan_min_rad = -3.0, pan_max_rad = 3.0;    ///< "pan_limits_deg": [min, max]
  double tilt_min_rad = -1.0, tilt_max_rad = 1.0;  ///< "tilt_limits_deg": [min, max]
  double home_distance_m = 2.0;  ///< "home_distance_mm": aim point along z after home()
  /// "range_mm": [min, max] distance from the camera at which the target can be measured; an aim
  /// point outside it is out of the instrument's measuring volume.
  double range_min_m = 0.3, range_max_m = 10.0;
};

struct SessionConfig {
  std::string path;              ///< the configuration file itself
  std::string instrument;        ///< "rig" or "fake"
  std::string camera;            ///< camera source URI (may be empty for "fake")
  std::string stage;             ///< stage URI (may be empty for "fake")
  std::string rig_file;          ///< resolved path, empty if absent
  std::string calibration_file;  ///< resolved path (required)
  std::string target_file;       ///< resolved path, empty if absent
  std::string sim_target;        ///< "sim_target": the rig's static target measured (sim camera)
  std::string frame_name = "ref";
  /// p_in_frame = frame_from_ref * p_in_ref; identity for "ref".
  Rigid3d frame_from_ref = Rigid3d::Identity();
  FakeInstrumentConfig fake;
};

/// Reads and validates a session configuration. Throws FormatError(path, field, what).
SessionConfig load_session_config(const std::string& path);

}  // namespace omni
