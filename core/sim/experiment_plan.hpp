// Planning the simulated experiments (docs/simulation.md "Experiments"): which camera takes
// which frame at which TRUE stage angles, what the encoders read, and what each camera sees.
// Planning is pure geometry (no pixels), so tests can check every frame cheaply; rendering and
// writing the sequence is run_experiment() (experiments.hpp).
//
// Randomness: the encoder noise of stage position `step` comes from its own generator seeded by
// (seed, experiment, step), so a plan is the same whatever the thread count or frame subset.
#pragma once

#include <cstdint>
#include <string>
#include <variant>
#include <vector>

#include "core/geometry/rigid.hpp"
#include "core/sim/rig.hpp"

namespace omni::sim {

/// An object in a planned frame, with its ground truth.
struct SceneObject {
  std::string name;  ///< "board", "target", or a static target's name
  std::variant<DotTarget, Checkerboard> pattern;
  Rigid3d cam_from_object = Rigid3d::Identity();      ///< this frame's camera from the object
  Eigen::Vector3d reference_point_in_ref_m{0, 0, 0};  ///< target reference point / board origin
  bool fully_in_view = true;
};

struct PlannedFrame {
  int step = 0;        ///< stage position number (frames of one step share angles and time)
  std::string camera;  ///< "main", "aux1", ...
  std::string tag;  ///< "axis1", "axis2", "link", a static target's name, "rail", "room", "V7…"
  double time_s = 0;
  double pan_true_rad = 0, tilt_true_rad = 0;        ///< where the stage really is
  double pan_reading_rad = 0, tilt_reading_rad = 0;  ///< what its encoders read
  Rigid3d ref_from_cam = Rigid3d::Identity();        ///< the MAIN camera at the true angles
  std::vector<SceneObject> objects;                  ///< what `camera` sees, in paint order
};

struct PlanOptions {
  std::string experiment;  ///< one of experiment_names()
  uint64_t seed = 1;       ///< encoder noise (and, in run_experiment, image noise)
  double step_deg = 1.0;   ///< calib-outside sweep step; must divide into (0, 90]
  /// Throws InvalidArgument naming the bad field.
  void check() const;
};

/// "calib-outside", "calib-inside", "T2", "R29", "V7".
const std::vector<std::string>& experiment_names();

/// The T2 rail: distances of the target's reference point from its first position [m]
/// (0 then the seed's Table 2: 78.5 … 1871.4 mm).
const std::vector<double>& rail_distances_m();

/// Plans `options.experiment` on `rig`. Throws InvalidArgument for an unknown experiment or bad
/// options, and omni::Error if the geometry cannot be met (a target that no aim brings into view).
std::vector<PlannedFrame> plan_experiment(const Rig& rig, const PlanOptions& options);

/// Encoder reading for a true angle: reading_from_true, plus N(0, σ) from `normal01` (one standard
/// normal draw), quantised to the resolution.
double encoder_reading(const EncoderModel& model, const EncoderNoise& noise, double true_rad,
                       double normal01);

/// Rotation of a target facing the station: z (into the board) along `dir`, x horizontal to the
/// right as seen from the station, y = z × x (down-ish). `dir` must not be vertical. Inline:
/// the trajectory reader (plugin/tracking) uses it without linking the simulation.
inline Eigen::Matrix3d facing_rotation(const Eigen::Vector3d& dir) {
  const Eigen::Vector3d z = dir.normalized();
  const Eigen::Vector3d x = Eigen::Vector3d::UnitY().cross(z).normalized();
  Eigen::Matrix3d r;
  r.col(0) = x;
  r.col(1) = z.cross(x);
  r.col(2) = z;
  return r;
}

/// The direction in R of pan `pan_rad` to the right (+x) and elevation `elevation_rad` up (−y)
/// for ideal axes [rad].
Eigen::Vector3d ideal_direction(double pan_rad, double elevation_rad);

/// The seed mixing used everywhere in the simulation (splitmix64 of the three values).
uint64_t mix_seed(uint64_t seed, uint64_t a, uint64_t b);

}  // namespace omni::sim
