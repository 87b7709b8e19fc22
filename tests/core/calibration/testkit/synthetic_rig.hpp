// A point-level synthetic rig for the calibration and measurement tests and the benchmark: the
// reference rig's geometry (docs/simulation.md "paper-2024") with exact projections plus Gaussian
// pixel and encoder noise. No images: accuracy here is judged against the true model the data came
// from.
#pragma once

#include <random>
#include <vector>

#include "core/calibration/observations.hpp"
#include "core/kinematics/two_axis_model.hpp"

namespace omni::testkit {

struct SyntheticRig {
  TwoAxisModel truth;            ///< true axes and encoder models
  double repeatability_rad = 0;  ///< σ of a reading (random)
  double pixel_sigma_px = 0.05;  ///< σ of a detected corner/dot
  camera::Intrinsicsd main_camera;
  std::vector<camera::Intrinsicsd> aux_cameras;
  std::vector<Rigid3d> aux_from_ref;  ///< fixed aux cameras
  Rigid3d ref_from_board;             ///< board on the moving part, in R at zero readings
  std::vector<Eigen::Vector3d> board_points;
  Rigid3d ref_from_link;  ///< fixed link target seen by main and aux 0 at zero
  std::vector<Eigen::Vector3d> link_points;
  unsigned width = 2592, height = 1944;
};

/// The reference rig. `harmonics` false gives perfect encoders (scale 1, no harmonics).
SyntheticRig make_rig(bool harmonics = true);

struct SweepOptions {
  double pan_step_deg = 2.0;   ///< axis-1 sweep over 360°
  double tilt_step_deg = 2.0;  ///< axis-2 sweep over 360°
  double pan_range_deg = 360.0;
  double tilt_range_deg = 360.0;
};

/// The seed's outside-in data from the rig, noisy with `rng`.
OutsideInData simulate_outside_in(const SyntheticRig& rig, std::mt19937& rng,
                                  const SweepOptions& opt = {});

/// Static 7×7 dot targets (15 mm pitch) placed at `distance_m` in front of the camera at the
/// given (pan, tilt) [deg]; returns ref_from_target per target.
std::vector<Rigid3d> place_targets(const SyntheticRig& rig,
                                   const std::vector<std::pair<double, double>>& pan_tilt_deg,
                                   double distance_m);
std::vector<Eigen::Vector3d> dot_grid_points();

/// The inside-out scene of the bundle test and benchmark: four static targets at 2 m, at pan 0,
/// 90, 180, 270 deg (tilt 0, 5, -5, 0).
std::vector<Rigid3d> four_targets(const SyntheticRig& rig);
/// (pan, tilt) readings [deg] around each pan of `pan_centres_deg`: pan ± `pan_half_deg` about it
/// in steps of `pan_step_deg`, tilt ±6 in steps of `tilt_step_deg`.
std::vector<std::pair<double, double>> readings_around(const std::vector<double>& pan_centres_deg,
                                                       double pan_half_deg, double pan_step_deg,
                                                       double tilt_step_deg);

/// Inside-out data: every (pan, tilt) reading of `readings_deg` at which some target is fully in
/// view gives one view per visible target.
InsideOutData simulate_inside_out(const SyntheticRig& rig, const std::vector<Rigid3d>& targets,
                                  const std::vector<std::pair<double, double>>& readings_deg,
                                  std::mt19937& rng);

/// Largest |true model error − estimated model error| over readings in [lo, hi] [rad].
double encoder_curve_error(const EncoderModel& truth, const EncoderModel& est, double lo_rad,
                           double hi_rad);

/// What a user feels in relative measurements: a static point 2 m from the station, seen at
/// readings over the whole pan range (tilt −30°, 0°, 30°), reconstructed with `est`; the RMS of
/// its reconstruction errors about their mean [m] (a constant offset, common to all, cancels in
/// distances).
double reconstruction_spread(const TwoAxisModel& est, const TwoAxisModel& truth);

}  // namespace omni::testkit
