// Scoring measurements against the simulation's truth (docs/accuracy.md; the T1 axis figures
// are core/calibration/calibration_metrics.hpp): distance errors (T2, R29, V7), the A + L/K line,
// and the uncertainty checks (coverage of the 95 % ellipsoid and the normalised error eᵀΣ⁻¹e, which
// should follow χ²(3)). Inside: metres and radians; the *_mm / *_deg names are what the study
// reports.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace omni::study {

/// Running statistics of signed errors.
struct ErrorStats {
  std::vector<double> errors_m;
  void add(double e_m) { errors_m.push_back(e_m); }
  double mean_abs_mm() const;
  double max_abs_mm() const;
  double rms_mm() const;
  size_t size() const { return errors_m.size(); }
};

/// The uncertainty check: normalised errors of 3-D points.
struct NeesStats {
  std::vector<double> nees;          ///< eᵀΣ⁻¹e per point
  std::vector<double> predicted_m2;  ///< trace(Σ)/3 per point (mean predicted variance per axis)
  std::vector<double> error_m2;      ///< |e|²/3 per point
  /// Adds one point; skipped when Σ is not positive definite.
  void add(const Eigen::Vector3d& error_m, const Eigen::Matrix3d& covariance_m2);
  double coverage95() const;  ///< share with eᵀΣ⁻¹e ≤ χ²₃(0.95) = 7.8147
  double mean() const;
  /// RMS error over RMS predicted σ (1.0 when the covariance is honest).
  double rms_ratio() const;
  size_t size() const { return nees.size(); }
};

/// |Δl| ≤ A + L/K: K from a least-squares slope of |Δl| on L, A the smallest offset bounding
/// every point. L and Δl in metres; A returned in mm. K = +inf when the slope is not positive.
struct LengthLine {
  double a_mm = 0;
  double k = 0;
};
LengthLine fit_length_line(const std::vector<double>& lengths_m, const std::vector<double>& dl_m);

}  // namespace omni::study
