// From a solved bundle problem to a Calibration (bundle_solve.cpp solves it): the model
// covariance from the normal equations, the restart check, the provenance and the quality gates
// that refuse it (docs/calibration.md "Bundle").
#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "core/calibration/bundle_detail.hpp"
#include "core/calibration/normal_equations.hpp"
#include "core/common/error.hpp"
#include "core/geometry/axis_line_tangent.hpp"

namespace omni::detail {

Calibration::Covariance model_covariance(const NormalSummary& ns, const ModelBlocks& b,
                                         const std::string& weakest, BundleReport* report) {
  const auto t0 = std::chrono::steady_clock::now();
  // S⁻¹ of the normal equations, in our own column order. (Ceres's Covariance orders the
  // parameter blocks by their addresses, so its rounding followed the heap's layout, which
  // changes with the threads' timing: two runs on the same data differed in the 13th digit.)
  if (!ns.positive_definite) {
    throw CalibrationError(
        "bundle calibration: the normal matrix is singular, some parameter is not observable "
        "from these data (too small an angle range, too few views, collinear views or a single "
        "static pose); its weakest direction: " +
        weakest);
  }
  const std::vector<const double*> blocks = b.ordered();
  constexpr int kTangent[6] = {4, 4, 1, 4, 1, 4};  // axis lines, scales, harmonics
  std::vector<std::pair<int, int>> where;          // per block: (row in the 18, column of S or -1)
  for (size_t k = 0, row = 0; k < blocks.size(); row += kTangent[k], ++k) {
    const auto it = ns.column_of.find(blocks[k]);  // a block held constant has no column
    where.emplace_back(static_cast<int>(row), it == ns.column_of.end() ? -1 : it->second);
  }
  Calibration::Covariance c = Calibration::Covariance::Zero();
  for (size_t i = 0; i < blocks.size(); ++i) {
    for (size_t j = 0; j < blocks.size(); ++j) {
      if (where[i].second < 0 || where[j].second < 0) continue;
      c.block(where[i].first, where[j].first, kTangent[i], kTangent[j]) =
          ns.reduced_inverse.block(where[i].second, where[j].second, kTangent[i], kTangent[j]);
    }
  }
  if (!c.allFinite()) {
    throw CalibrationError("bundle calibration: the covariance is not finite (unobservable data)");
  }
  if (report) {
    report->covariance_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  return c;
}

namespace {

// Re-solves from the model moved by +1σ in every estimated tangent coordinate (weights and σ as
// they are) and returns the largest |shift|/σ of the solution it comes back to; every
// parameter is restored afterwards.
double restart_shift_sigma(BundleProblem* bp, const BundleOptions& options,
                           const Calibration::Covariance& cov) {
  std::vector<double*> all;
  bp->problem.GetParameterBlocks(&all);
  std::vector<std::vector<double>> saved;
  for (double* p : all) {
    const int n = bp->problem.ParameterBlockSize(p);
    saved.emplace_back(p, p + n);
  }
  const TwoAxisModel solution = bp->model.model();
  Eigen::Matrix<double, 18, 1> sigma;
  for (int i = 0; i < 18; ++i) sigma[i] = std::sqrt(std::max(0.0, cov(i, i)));
  {
    TwoAxisModel moved = solution;
    Eigen::Vector4d d1 = sigma.segment<4>(0), d2 = sigma.segment<4>(4);
    moved.axis1 = solution.axis1.plus(d1);
    moved.axis2 = solution.axis2.plus(d2);
    EncoderLinear e1 = EncoderLinear::from_model(solution.encoder1);
    EncoderLinear e2 = EncoderLinear::from_model(solution.encoder2);
    for (int i = 0; i < 5; ++i) {
      e1.p[i] += sigma[8 + i];
      e2.p[i] += sigma[13 + i];
    }
    moved.encoder1 = e1.to_model();
    moved.encoder2 = e2.to_model();
    const ModelBlocks mb(moved);
    const std::vector<const double*> from = mb.ordered();
    const std::vector<double*> to = bp->model.ordered();
    const int sizes[6] = {6, 6, 1, 4, 1, 4};
    for (int k = 0; k < 6; ++k) {
      if (bp->problem.IsParameterBlockConstant(to[k])) continue;
      std::copy(from[k], from[k] + sizes[k], to[k]);
    }
  }
  ceres::Solver::Options so = solver_options(bp, options);
  double shift = std::numeric_limits<double>::infinity();
  try {
    solve_once(bp, so);
    const TwoAxisModel back = bp->model.model();
    Eigen::Matrix<double, 18, 1> d = Eigen::Matrix<double, 18, 1>::Zero();
    d.segment<4>(0) = axis_line_minus(back.axis1, solution.axis1);
    d.segment<4>(4) = axis_line_minus(back.axis2, solution.axis2);
    const EncoderLinear b1 = EncoderLinear::from_model(back.encoder1);
    const EncoderLinear b2 = EncoderLinear::from_model(back.encoder2);
    const EncoderLinear s1 = EncoderLinear::from_model(solution.encoder1);
    const EncoderLinear s2 = EncoderLinear::from_model(solution.encoder2);
    for (int i = 0; i < 5; ++i) {
      d[8 + i] = b1.p[i] - s1.p[i];
      d[13 + i] = b2.p[i] - s2.p[i];
    }
    shift = 0;
    for (int i = 0; i < 18; ++i) {
      if (sigma[i] > 0) shift = std::max(shift, std::abs(d[i]) / sigma[i]);
    }
  } catch (const CalibrationError&) {
  }
  for (size_t k = 0; k < all.size(); ++k) std::copy(saved[k].begin(), saved[k].end(), all[k]);
  return shift;
}

}  // namespace

void finish_calibration(BundleProblem* bp, const BundleOptions& options, const char* method,
                        Calibration* out, BundleReport* report) {
  const NormalSummary ns = summarise_normal_equations(*bp, options.num_threads);
  const WeakDirection weak = weakest_direction(ns);
  out->model = bp->model.model();
  out->estimated = bp->estimated;
  // The values the last solve and the covariance used (the noise estimates' own numbers).
  out->pan_repeatability_rad = bp->priors.empty() ? 0.0 : out->noise.pan.sigma;
  out->tilt_repeatability_rad = bp->priors.empty() ? 0.0 : out->noise.tilt.sigma;
  out->valid_range = bp->range;
  out->provenance.method = method;
  out->provenance.date_utc = utc_now_iso8601();
  out->provenance.software_version = software_version();
  if (bp->weightings.size() > 1) {
    std::ostringstream notes;
    notes << "pixel sigma per camera and data set:";
    for (size_t g = 0; g < bp->weightings.size(); ++g) {
      notes << (g ? ", " : " ") << bp->set_names[g] << " " << 1.0 / bp->weightings[g].inv_sigma
            << " px";
    }
    out->provenance.notes = notes.str();
  }
  for (const auto& [blk, inv_sigma] : bp->harmonic_priors) {
    const bool pan = blk == bp->model.harm1;
    const double span = pan ? bp->range.pan_span_rad() : bp->range.tilt_span_rad();
    std::ostringstream note;
    note << (out->provenance.notes.empty() ? "" : "; ") << (pan ? "pan" : "tilt")
         << " encoder harmonics: readings span " << span * 180.0 / M_PI << " deg (< "
         << options.harmonics_min_range_deg << "), estimated under the prior of an amplitude bound "
         << options.harmonic_bound_rad * 180.0 / M_PI << " deg (sigma " << 180.0 / M_PI / inv_sigma
         << " deg per coefficient)";
    out->provenance.notes += note.str();
  }
  if (report) {
    report->view_corrections_rad.clear();
    for (const auto& c : bp->corrections) report->view_corrections_rad.emplace_back(c[0], c[1]);
  }
  if (!options.compute_covariance) return;  // no covariance, no gates (status not checked)
  out->covariance = model_covariance(ns, bp->model, weak.words, report);
  assess_quality(out, weak.sigma_inflation, weak.words, -1.0, bp->unsettled, options.quality);
  // The restart costs one more solve: only for a calibration that passed everything else.
  if (options.quality.check_restart && !out->quality.failed()) {
    const double shift = restart_shift_sigma(bp, options, out->covariance);
    assess_quality(out, weak.sigma_inflation, weak.words, shift, bp->unsettled, options.quality);
  }
  if (out->quality.failed() && !options.keep_failed) {
    std::string msg = std::string("bundle calibration (") + method + ") refused:";
    for (size_t i = 0; i < out->quality.reasons.size(); ++i) {
      msg += (i ? "; " : " ") + out->quality.reasons[i];
    }
    throw CalibrationError(msg);
  }
}

}  // namespace omni::detail
