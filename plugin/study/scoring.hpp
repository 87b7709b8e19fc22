// Scoring measurements against the simulation's truth (docs/accuracy.md; the T1 axis figures
// are core/calibration/calibration_metrics.hpp): distance errors (T2, R29, V7), the A + L/K line,
// and the uncertainty checks (coverage of the 95 % ellipsoid and the normalised error eᵀΣ⁻¹e, which
// should follow χ²(3)). Inside: metres and radians; the *_mm / *_deg names are what the study
// reports.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/calibration/calibration.hpp"
#include "core/io/sequence.hpp"
#include "core/measure/sequence_measurement.hpp"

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

/// Silent failures (issue 11): a point measured without a failure status whose error is more
/// than 5σ (Mahalanobis distance √(eᵀΣ⁻¹e) > 5) or above 1 mm, or a distance error above 1 mm.
inline constexpr double kSilentSigmas = 5.0;
inline constexpr double kSilentErrorM = 1e-3;

/// What a study accumulates for one (calibration, pose) pair over all seeds or rigs.
struct MethodScore {
  ErrorStats distance;                  ///< the experiment's distance errors
  ErrorStats xyz;                       ///< per-coordinate errors of absolute points
  NeesStats nees;                       ///< absolute points against their Σ_p
  std::vector<double> lengths_m, dl_m;  ///< V7
  int silent_failures = 0;              ///< points and distances, as kSilent* define them
  int over_5_sigma = 0;                 ///< of which points off by more than kSilentSigmas σ
  int over_1_mm = 0;                    ///< of which points or distances off by more than 1 mm
  int failed_frames = 0;                ///< frames measured with a failure status (not silent)
  /// Per point in `nees` (filled when score_sequence is given the calibration): ∂p_R/∂(18
  /// calibration parameters) and Σ_p, for the spread of the NEES mean of points that share one
  /// calibration's error (nees_mean_sigma_shared).
  std::vector<Eigen::Matrix<double, 3, Calibration::kNumParameters>> calibration_jacobians;
  std::vector<Eigen::Matrix3d> point_covariances;
};

/// Appends `from`'s points, distances and counts to `to` (in that order, so pooling rig by rig
/// gives the same numbers as scoring every rig into one MethodScore).
void append_score(const MethodScore& from, MethodScore* to);

/// A MethodScore's pooled part (errors, NEES, counts; not the calibration Jacobians) as JSON,
/// every number written so that it reads back to the same double, and back. score_from_json
/// throws FormatError naming `file` and the field for a missing or non-numeric value.
nlohmann::json score_to_json(const MethodScore& m);
MethodScore score_from_json(const nlohmann::json& j, const std::string& file,
                            const std::string& field);

/// The standard deviation of the NEES mean of `m`'s points were their Σ_p honest, when they all
/// come from one calibration of covariance S (docs/accuracy.md "Random rigs"): the points' errors
/// e_i = J_i·δ + ε_i share δ ~ N(0, S), so Var(mean) = (6n + 2 Σ_{i≠j} tr(M_i S M_j S)) / n² with
/// M_i = J_iᵀ Σ_i⁻¹ J_i, not 6/n. NaN without points or Jacobians.
double nees_mean_sigma_shared(const MethodScore& m, const Calibration::Covariance& s);

/// The same for points of several independent calibrations: the points of groups[g] share the
/// error of calibration g (covariance s[g]) and no other, so only pairs within a group add to
/// the variance. NaN without points or Jacobians.
double nees_mean_sigma_shared(const std::vector<MethodScore>& groups,
                              const std::vector<const Calibration::Covariance*>& s);

/// How many calibrations a random rig needs for its NEES mean's spread (nees_mean_sigma_shared,
/// one `sigma` per test) to be at most `target` on every test (docs/accuracy.md "Random rigs").
/// `c` itself when every sigma meets the target, when one is NaN (nothing to judge: the method
/// was refused) or when c ≥ cap. Else the count at which it would were σ² to fall as 1/C (its
/// shared part does, the calibrations being independent; its independent part 6/n does while the
/// repetitions grow with C), at least c + 1 and at most cap.
int calibrations_needed(int c, const std::vector<double>& sigma, double target, int cap);

/// Scores the measured rows of one sequence of `experiment` ("T2": distances from the first
/// position; "R29": adjacent positions; "V7": the pairs "… end1"/"… end2") against the truth of
/// `seq` (the object named "target"), adding to `score`. Returns the per-sequence detail:
/// {"failed_frames", "silent_failures", "distances": [{true_mm, measured_mm, error_mm}]}. With
/// `calibration` (the one the rows were measured with), each scored point's calibration
/// Jacobian and Σ_p are kept too (MethodScore::calibration_jacobians).
nlohmann::json score_sequence(const std::string& experiment, const io::Sequence& seq,
                              const std::vector<MeasuredRow>& rows, MethodScore* score,
                              const Calibration* calibration = nullptr);

/// The summary of a MethodScore (keys: docs/accuracy.md): mean/max/rms distance errors, xyz
/// errors, silent failures; with `with_uncertainty` coverage95, nees_mean, …; with `v7` the
/// A + L/K line.
nlohmann::json method_json(const MethodScore& m, bool with_uncertainty, bool v7);

}  // namespace omni::study
