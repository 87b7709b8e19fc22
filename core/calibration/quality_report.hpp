// What a calibration knows about its own quality and its noise: the limits it was checked against,
// the figures checked, the verdict with its reasons (docs/calibration.md "Quality gates"), and the
// variance components estimated from the data (docs/calibration.md "Noise learned from the
// data"). Plain types: the calibration file stores them (calibration_file.hpp), the bundle fills
// them (bundle.hpp), the loader refuses a calibration whose verdict is "failed".
#pragma once

#include <string>
#include <vector>

namespace omni {

/// Limits a bundle calibration must meet to be accepted. Each figure is per data set where it
/// depends on the data (outside-in, inside-out). Units at the edge: px, mm, degrees.
struct QualityLimits {
  /// Robust σ of the bundle's reprojection errors (median-based) over the pixel σ of the same
  /// points fitted view by view (a free pose per view, no stage model): far above 1 means the
  /// two-axis model does not explain the images (wrong target association, wrong intrinsics, a
  /// divergent solution).
  double max_residual_ratio = 3.0;
  /// Points the robust loss down-weighted (beyond 3σ), as a share of the data set's points; and
  /// views inconsistent with their readings, as a share of its views.
  double max_outlier_fraction = 0.05;
  /// A view whose points' RMS error is beyond this many pixel σ does not fit what its readings
  /// predict (another target than its tag names, a stage that had not settled).
  double inconsistent_view_sigmas = 8.0;
  /// 1-σ of an axis direction / position.
  double max_direction_sigma_deg = 2.0;
  double max_point_sigma_mm = 50.0;
  /// 1-σ of an encoder model's angle correction, largest over the calibrated range.
  double max_encoder_sigma_deg = 0.05;
  /// Largest σ inflation along any direction of the Jacobi-scaled normal matrix (1/√λ_min):
  /// how much worse one combination of parameters is known than its members alone. Above it
  /// the normal matrix is near singular and the weakest direction is named. The limit guards
  /// the numerics: the covariance's rounding grows as the inflation squared (9e-8 of σ at 1e5),
  /// so 1e6 keeps it near 1e-5 of σ. What a weak direction costs in millimetres and degrees is
  /// judged by the axis and encoder σ gates and by each point's Σ_p (docs/calibration.md
  /// "Quality gates"): better data can raise the inflation while no σ grows.
  double max_sigma_inflation = 1e6;
  /// The solution is re-solved from a start moved by 1σ of every model parameter; it must come
  /// back within this many σ (a well-defined minimum).
  double max_restart_shift_sigma = 0.05;
  bool check_restart = true;
  /// Throws InvalidArgument naming the bad limit.
  void check() const;
};

/// The fit of one data set (outside-in, inside-out).
struct DataSetFit {
  std::string name;
  int points = 0;
  int outliers = 0;
  double rms_px = 0;           ///< RMS per coordinate of the bundle's reprojection errors
  double robust_sigma_px = 0;  ///< median |error| / 1.1774 (Rayleigh median), per coordinate
  double view_sigma_px = 0;    ///< the same points fitted by a free pose per view (PnP)
  int views = 0;               ///< views (stage poses) with an angle correction
  int outlier_views = 0;       ///< views whose correction is beyond 3σ of the repeatability
  /// Views whose points' RMS error is beyond inconsistent_view_sigmas pixel σ.
  int inconsistent_views = 0;
  std::vector<std::string> inconsistent_view_names;  ///< the first few of them
};

struct CalibrationQuality {
  enum class Status { kNotChecked, kPassed, kFailed };
  Status status = Status::kNotChecked;
  std::vector<std::string> reasons;  ///< why it failed (empty when passed)
  QualityLimits limits;              ///< the limits it was checked against
  std::vector<DataSetFit> data_sets;
  double axis_direction_sigma_deg[2] = {0, 0};
  double axis_point_sigma_mm[2] = {0, 0};
  double encoder_sigma_deg[2] = {0, 0};  ///< largest over the calibrated range
  double sigma_inflation = 0;            ///< 1/√λ_min of the scaled normal matrix
  std::string weakest_direction;         ///< the eigenvector of λ_min in words
  double restart_shift_sigma = -1;       ///< -1: not checked

  bool failed() const { return status == Status::kFailed; }
};

/// "passed", "failed", "not_checked".
const char* quality_status_name(CalibrationQuality::Status s);

/// One estimated variance component (Förstner's estimator, docs/calibration.md): a pixel σ of
/// one camera in one data set, or an encoder's repeatability.
struct VarianceEstimate {
  std::string name;           ///< "inside-out main", "outside-in aux2", "pan", ...
  double sigma = 0;           ///< px or rad
  double sigma_of_sigma = 0;  ///< its standard uncertainty, σ/√(2r)
  int observations = 0;       ///< residual components in the group
  double redundancy = 0;      ///< r = n − tr(N⁻¹N_g)
  bool estimated = false;     ///< false: given (or not estimable from these data; see `note`)
  std::string note;
};

struct NoiseEstimates {
  std::vector<VarianceEstimate> pixel;  ///< per camera and data set
  VarianceEstimate pan, tilt;           ///< encoder repeatability per axis [rad]
  int rounds = 0;                       ///< outer iterations of the estimation
};

}  // namespace omni
