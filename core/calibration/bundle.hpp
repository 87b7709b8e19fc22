// Bundle calibration with Ceres (docs/model.md "Calibrating the axes"; docs/calibration.md "Bundle
// calibration").
//
// Outside-in (the seed's aux-camera data): aux camera c sees board point X_k at view i as
//   u = π_c( cam_from_ref_c · M1(α_i)·M2(β_i) · ref_from_board · X_k )
// plus the link target L at zero readings, seen by the main camera (u = π(ref_from_link·X), this
// pins the gauge: the main camera at zero readings IS R) and by the link aux camera.
// Inside-out: the main camera sees static target j at view i as
//   u = π( [M1(α_i)·M2(β_i)]⁻¹ · ref_from_target_j · X_k ).
// In both, α_i = E1(a_i + δa_i), β_i = E2(b_i + δb_i): E_k the encoder model in linear form
// (EncoderLinear: scale, 2 harmonics; zero at zero, so R stays defined at zero readings), a_i, b_i
// the readings and (δa_i, δb_i) a per-view correction with the encoder repeatability as a Gaussian
// prior. Axis lines live on AxisLineManifold (4 DoF each). Pixel residuals are whitened by the
// pixel σ (given, or estimated from the residuals) and robustified by Huber weights per point
// (iteratively reweighted). The parameter covariance (ceres::Covariance, SPARSE_QR) is returned
// in Calibration's documented 18-parameter order.
//
// Unobservable data are refused with omni::CalibrationError and the reason: too few views, an axis
// turning less than `min_range_deg` (one static pose included), a rank-deficient Jacobian. A
// solution that fails a quality gate (QualityLimits: residuals far above the data's pixel σ, too
// many outliers, a parameter σ above its limit, a near-singular normal matrix, a solution that
// does not return to itself from a moved start) is refused likewise, unless `keep_failed`.
// The pixel σ per camera and data set and the encoders' repeatability per axis are estimated
// from the data (Förstner's variance component estimation) unless given.
#pragma once

#include <vector>

#include "core/calibration/calibration.hpp"
#include "core/calibration/observations.hpp"

namespace omni {

struct BundleOptions {
  /// σ of a detected point [px]; <= 0: estimated per camera and data set from the data
  /// (variance components, docs/calibration.md "Noise learned from the data").
  double pixel_sigma_px = 0;
  /// The encoders' repeatability σ [rad]: the prior σ of the angle corrections (one per
  /// outside-in step, one per inside-out frame).
  /// `estimate_repeatability`: estimated per axis from the data, these values only start the
  /// iteration (the result does not depend on them where the data determine it; where they do
  /// not, the value is kept and the estimate's note says so). Else they are used as given; 0
  /// treats the readings as exact (no corrections; 5-15× worse in the pre-study,
  /// docs/simulation.md).
  double pan_repeatability_rad = 0.001 * M_PI / 180.0;
  double tilt_repeatability_rad = 0.001 * M_PI / 180.0;
  bool estimate_repeatability = true;
  enum class Harmonics { Auto, Estimate, Fixed };
  /// Auto: estimate an axis's harmonics only where its readings span >= `harmonics_min_range_deg`.
  Harmonics harmonics = Harmonics::Auto;
  double harmonics_min_range_deg = 90.0;
  /// The bound on each encoder harmonic's amplitude [rad]: the stage's periodic angle error, from
  /// its specification. Auto: the harmonics of an axis whose readings span less than
  /// `harmonics_min_range_deg` cannot be told from its scale and axis line by the data; they are
  /// estimated with a Gaussian prior on each linear coefficient of σ = bound/√6 (the spread of a
  /// sine coefficient of an amplitude uniform in [0, bound] with any phase), so that Σ_cal
  /// carries what they may do where the data do not reach (docs/calibration.md "Harmonics the
  /// data cannot see"). 0: fixed at zero and absent from Σ_cal (points far from the data then
  /// understate their σ).
  double harmonic_bound_rad = 0.03 * M_PI / 180.0;
  bool estimate_scale = true;
  double huber_threshold = 3.0;  ///< in units of σ
  /// Outer rounds of robust reweighting and noise estimation (each a warm re-solve); they stop
  /// when the weights are stable and every σ changed by less than `noise_tolerance` (relative).
  /// Förstner's iteration converges linearly; where two components are barely told apart the
  /// rate is slow (0.83 per round on random rig 8's outside-in data: 22 rounds), so 40.
  int max_rounds = 40;
  double noise_tolerance = 1e-3;
  int max_iterations = 100;
  /// Threads of the parts whose sums are taken in a fixed order (the per-view evaluations of the
  /// noise estimation). Ceres itself runs on one thread: its multi-threaded reductions add in
  /// the order the threads finish, which made two runs differ (246.31 vs 246.94 px on one
  /// collapsed data set). The result is bit-identical for any value (tested).
  int num_threads = 2;
  int min_views = 6;           ///< fewer -> CalibrationError
  double min_range_deg = 5.0;  ///< an axis turning less -> CalibrationError
  /// The quality gates (calibration_quality.cpp). Generous on purpose: the outside-in data of
  /// the reference rig leave a legitimately weak direction (the single link view's rotation
  /// about the link target, σ ≈ 0.25° / 9 mm at the axes, shared by the paper method); these
  /// limits catch data that say next to nothing or that the model does not explain.
  QualityLimits quality;
  /// A calibration failing a gate: false throws CalibrationError with the reasons; true returns
  /// it with quality.status == kFailed (written with --force, refused by read_calibration).
  bool keep_failed = false;
  bool compute_covariance = true;
  /// Throws InvalidArgument naming the bad option.
  void check() const;
};

/// What the bundle found besides the calibration (for the study and diagnostics).
struct BundleReport {
  /// Per step (outside) / frame (inside); joint: the outside-in steps, then the inside-out
  /// frames.
  std::vector<Eigen::Vector2d> view_corrections_rad;
  std::vector<Rigid3d> cam_from_ref;             ///< outside-in: per aux camera
  Rigid3d ref_from_board = Rigid3d::Identity();  ///< outside-in
  std::vector<Rigid3d> ref_from_target;          ///< inside-out: per target
  std::vector<double> pixel_sigma_px;            ///< per noise group (calibration.noise.pixel)
  int iterations = 0;
  double solve_seconds = 0;
  double covariance_seconds = 0;
  double final_cost = 0;
};

/// Outside-in bundle started from the paper method's result (run internally on the same data).
Calibration calibrate_bundle_outside_in(const OutsideInData& data,
                                        const BundleOptions& options = {},
                                        BundleReport* report = nullptr);

/// Inside-out bundle. `initial` (may be null) is the starting model; without one the axes are
/// initialised from the screw axes of view pairs that differ in one reading only (CalibrationError
/// if there are none).
Calibration calibrate_bundle_inside_out(const InsideOutData& data,
                                        const BundleOptions& options = {},
                                        const TwoAxisModel* initial = nullptr,
                                        BundleReport* report = nullptr);

/// Joint bundle: one adjustment of an outside-in and an inside-out data set of the same rig
/// (docs/calibration.md "Joint bundle"). Shared: both axis lines, both encoder models, and R (the
/// main camera at zero readings, which both data sets see). Each data set keeps its own nuisance
/// parameters (aux extrinsics, board mount and link target; static target poses), its own
/// angle corrections (per step, per frame) and its own pixel σ. The inside-out views fix the axes
/// in R without the outside-in link's weak rotation; the outside-in sweeps see both encoders turn
/// through 360°, which the inside-out targets (±45° of pan) cannot. Started from the paper
/// method on the outside-in data. The report's view corrections are the outside-in steps, then
/// the inside-out frames; per_camera_rms_px the aux cameras, then the main camera's inside-out
/// views.
Calibration calibrate_bundle_joint(const OutsideInData& outside, const InsideOutData& inside,
                                   const BundleOptions& options = {},
                                   BundleReport* report = nullptr);

}  // namespace omni
