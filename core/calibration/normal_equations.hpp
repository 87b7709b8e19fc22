// The bundle's normal equations at the current parameters, reduced onto the parameters that are
// not view corrections (internal to core/calibration; docs/calibration.md "Noise learned from
// the data" and "Quality gates"). Two uses:
//   - Förstner's variance component estimation needs, per noise group g, the sum of its squared
//     whitened residuals and its redundancy r_g = n_g − tr(N⁻¹·N_g);
//   - the near-singularity gate needs the smallest eigenvalue of the Jacobi-scaled reduced
//     matrix and its eigenvector, named in words.
//
// N = JᵀJ of the whitened residuals (pixel blocks and correction priors), J in the tangent space
// of every block that is not held constant. The view corrections c_i (2 each) couple only with
// the other parameters x, so N = [[E, F], [Fᵀ, G]] with E block-diagonal and
//   S = G − Σ_i F_iᵀ E_i⁻¹ F_i,  (N⁻¹)_ii = E_i⁻¹ + K_i S⁻¹ K_iᵀ,  (N⁻¹)_ix = −K_i S⁻¹,
//   K_i = E_i⁻¹ F_i.
// A row j = (a on c_i, b on x) then has j N⁻¹ jᵀ = aᵀ(N⁻¹)_ii a + 2 aᵀ(N⁻¹)_ix b + bᵀ S⁻¹ b,
// summed per block and group. The per-block Jacobians are evaluated on `threads` threads, each a
// fixed slice of the blocks; every sum is then taken in block order, so the result does not
// depend on the thread count.
#pragma once

#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

#include "core/calibration/bundle_detail.hpp"

namespace omni::detail {

struct NormalSummary {
  bool positive_definite = false;   ///< S could be factored (else the traces are not filled)
  std::vector<double> pixel_sq;     ///< per weighting: Σ of its squared whitened residuals
  std::vector<double> pixel_rows;   ///< per weighting: residual components
  std::vector<double> pixel_trace;  ///< per weighting: tr(N⁻¹·N_g)
  /// The same sums over the inliers only (Huber weight 1): the trimmed estimator's input.
  std::vector<double> pixel_sq_in, pixel_rows_in;
  double prior_sq[2] = {0, 0}, prior_rows[2] = {0, 0}, prior_trace[2] = {0, 0};  ///< pan, tilt
  double prior_sq_in[2] = {0, 0}, prior_rows_in[2] = {0, 0};
  Eigen::MatrixXd reduced;  ///< S over the non-correction parameters (tangent space)
  /// S⁻¹: the covariance of those parameters (tangent space), in a fixed column order (the model's
  /// blocks first, ModelBlocks::ordered()); filled when positive_definite.
  Eigen::MatrixXd reduced_inverse;
  std::map<const double*, int>
      column_of;                    ///< each non-constant, non-correction block's first column
  std::vector<std::string> labels;  ///< per column of S, in words
};

NormalSummary summarise_normal_equations(const BundleProblem& bp, int threads);

/// The direction of least information of S after Jacobi scaling (D^-½ S D^-½, D = diag S): its
/// σ inflation 1/√λ_min (1 when every parameter is as well known as alone) and the eigenvector's
/// main components in words ("axis 2 position along R's +z (forward) against static target 3
/// translation along R's z"). Infinite inflation for a singular S.
struct WeakDirection {
  double sigma_inflation = 0;
  std::string words;
};
WeakDirection weakest_direction(const NormalSummary& s);

}  // namespace omni::detail
