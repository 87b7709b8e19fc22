#include <catch2/catch.hpp>
#include <cmath>

#include "core/calibration/bundle.hpp"
#include "core/calibration/paper_method.hpp"
#include "core/common/error.hpp"
#include "core/geometry/axis_line_tangent.hpp"
#include "tests/core/calibration/testkit/synthetic_rig.hpp"

namespace {
constexpr double kDeg = M_PI / 180.0;

// Normalised error eᵀΣ⁻¹e of the estimated parameters against the truth (Calibration's order).
double normalised_error(const omni::Calibration& cal, const omni::TwoAxisModel& truth, int* dof) {
  Eigen::Matrix<double, 18, 1> e;
  e.segment<4>(0) = omni::axis_line_minus(truth.axis1, cal.model.axis1);
  e.segment<4>(4) = omni::axis_line_minus(truth.axis2, cal.model.axis2);
  const auto t1 = omni::EncoderLinear::from_model(truth.encoder1);
  const auto t2 = omni::EncoderLinear::from_model(truth.encoder2);
  const auto c1 = omni::EncoderLinear::from_model(cal.model.encoder1);
  const auto c2 = omni::EncoderLinear::from_model(cal.model.encoder2);
  for (int i = 0; i < 5; ++i) {
    e[8 + i] = t1.p[i] - c1.p[i];
    e[13 + i] = t2.p[i] - c2.p[i];
  }
  std::vector<int> idx;
  for (int i = 0; i < 18; ++i)
    if (cal.estimated[i]) idx.push_back(i);
  Eigen::MatrixXd s(idx.size(), idx.size());
  Eigen::VectorXd es(idx.size());
  for (size_t a = 0; a < idx.size(); ++a) {
    es[a] = e[idx[a]];
    for (size_t b = 0; b < idx.size(); ++b) s(a, b) = cal.covariance(idx[a], idx[b]);
  }
  *dof = static_cast<int>(idx.size());
  return es.dot(s.ldlt().solve(es));
}

double dir_err_deg(const omni::AxisLine& a, const omni::AxisLine& b) {
  return std::acos(std::min(1.0, a.direction.dot(b.direction))) / kDeg;
}
// Where a point 2 m out lands after 30° about the estimated vs the true axis [m] (T1,
// docs/simulation.md).
double transfer_err(const omni::AxisLine& est, const omni::AxisLine& truth) {
  const Eigen::Vector3d p = truth.point + 2.0 * truth.direction.unitOrthogonal();
  return (est.motion(30 * kDeg) * p - truth.motion(30 * kDeg) * p).norm();
}
}  // namespace

TEST_CASE("outside-in bundle recovers the rig within its covariance and beats the paper method") {
  const omni::testkit::SyntheticRig rig = omni::testkit::make_rig(true);
  std::mt19937 rng(11);
  const omni::OutsideInData data = omni::testkit::simulate_outside_in(rig, rng);
  omni::BundleOptions opt;
  opt.pan_repeatability_rad = rig.repeatability_rad;
  opt.tilt_repeatability_rad = rig.repeatability_rad;
  omni::BundleReport report;
  const omni::Calibration bundle = omni::calibrate_bundle_outside_in(data, opt, &report);
  const omni::Calibration paper = omni::calibrate_paper(data);
  int dof = 0;
  const double nees = normalised_error(bundle, rig.truth, &dof);
  INFO("views " << data.views.size() << ", iterations " << report.iterations << ", solve "
                << report.solve_seconds << " s, covariance " << report.covariance_seconds << " s");
  INFO("NEES " << nees << " with " << dof << " dof; sigma_px " << bundle.residuals.pixel_sigma_px);
  INFO("transfer err axis1: bundle " << transfer_err(bundle.model.axis1, rig.truth.axis1) * 1e3
                                     << " mm, paper "
                                     << transfer_err(paper.model.axis1, rig.truth.axis1) * 1e3);
  INFO("transfer err axis2: bundle " << transfer_err(bundle.model.axis2, rig.truth.axis2) * 1e3
                                     << " mm, paper "
                                     << transfer_err(paper.model.axis2, rig.truth.axis2) * 1e3);
  const double enc1 =
      omni::testkit::encoder_curve_error(rig.truth.encoder1, bundle.model.encoder1, -M_PI, M_PI);
  INFO("encoder-1 curve error " << enc1 / kDeg << " deg (truth harmonics 0.008 + 0.003 deg)");
  CHECK(dof == 18);
  // χ²(18) 99.9 % quantile = 42.3: the truth lies inside the reported covariance.
  CHECK(nees < 42.3);
  CHECK(bundle.residuals.pixel_sigma_px == Approx(rig.pixel_sigma_px).epsilon(0.15));
  // The axes' transfer errors are dominated by the single link view that both methods share
  // (≈ 0.01° of direction, within the reported covariance: NEES above); what the bundle adds is
  // the encoder model, which the paper method ignores.
  const double spread_bundle = omni::testkit::reconstruction_spread(bundle.model, rig.truth);
  const double spread_paper = omni::testkit::reconstruction_spread(paper.model, rig.truth);
  INFO("reconstruction spread at 2 m: bundle " << spread_bundle * 1e3 << " mm, paper "
                                               << spread_paper * 1e3 << " mm");
  CHECK(spread_bundle <= spread_paper);
  const double enc1_paper =
      omni::testkit::encoder_curve_error(rig.truth.encoder1, paper.model.encoder1, -M_PI, M_PI);
  CHECK(enc1 < enc1_paper / 5);
  CHECK(enc1 < 0.003 * kDeg);
  CHECK(bundle.provenance.method == "bundle_outside");
}

TEST_CASE("inside-out bundle from several static targets") {
  const omni::testkit::SyntheticRig rig = omni::testkit::make_rig(true);
  std::mt19937 rng(5);
  const auto targets = omni::testkit::four_targets(rig);
  const auto readings = omni::testkit::readings_around({0, 90, 180, 270}, 8, 2, 3);
  const omni::InsideOutData data = omni::testkit::simulate_inside_out(rig, targets, readings, rng);
  REQUIRE(data.views.size() > 100);
  omni::BundleOptions opt;
  opt.pan_repeatability_rad = rig.repeatability_rad;
  opt.tilt_repeatability_rad = rig.repeatability_rad;
  // Inside-out views fix the encoder's slope at each target, not the angles between targets
  // (their poses are free): with 5 encoder parameters and 4 clusters the pan encoder's curve is
  // uncertain by ≈ 0.1° between the clusters, which the quality gate refuses. Kept here to check
  // that the covariance says so honestly (NEES below) and that the gate names it.
  opt.keep_failed = true;
  omni::BundleReport report;
  const omni::Calibration cal = omni::calibrate_bundle_inside_out(data, opt, nullptr, &report);
  REQUIRE(cal.quality.failed());
  REQUIRE(cal.quality.reasons.size() == 1);
  CHECK(cal.quality.reasons[0].find("pan encoder") != std::string::npos);
  CHECK(cal.quality.encoder_sigma_deg[0] > opt.quality.max_encoder_sigma_deg);
  INFO("views " << data.views.size() << ", solve " << report.solve_seconds << " s");
  INFO("axis1 dir " << dir_err_deg(cal.model.axis1, rig.truth.axis1) << " deg, pos "
                    << cal.model.axis1.distance_to(rig.truth.axis1.point) * 1e3 << " mm, sigma "
                    << cal.sigma(2) * 1e3 << " mm");
  INFO("axis2 dir " << dir_err_deg(cal.model.axis2, rig.truth.axis2) << " deg, pos "
                    << cal.model.axis2.distance_to(rig.truth.axis2.point) * 1e3 << " mm, sigma "
                    << cal.sigma(6) * 1e3 << " mm");
  CHECK(cal.provenance.method == "bundle_inside");
  CHECK(cal.residuals.rms_px == Approx(rig.pixel_sigma_px).epsilon(0.15));
  int dof = 0;
  const double nees = normalised_error(cal, rig.truth, &dof);
  INFO("NEES " << nees << " with " << dof << " dof");
  CHECK(nees < 42.3);
}

// σ of the pan encoder model's error true(r) − r at reading r, from the calibration covariance
// (the linear form's Jacobian [r, sin r, cos r − 1, sin 2r, cos 2r − 1], Calibration's order).
double pan_encoder_sigma(const omni::Calibration& cal, double r) {
  Eigen::Matrix<double, 5, 1> j;
  j << r, std::sin(r), std::cos(r) - 1, std::sin(2 * r), std::cos(2 * r) - 1;
  return std::sqrt(j.dot(cal.covariance.block<5, 5>(8, 8) * j));
}

TEST_CASE("harmonics the data cannot see are carried in the covariance, not left out") {
  // Static targets over ±36° of pan only: the pan encoder's harmonics cannot be told from its
  // scale and axis by these data (a span under 90°). With the stage's amplitude bound as their
  // prior, the covariance must cover the model's error all the way round; fixed at zero (bound
  // 0), it understates it far from the data, the silent failure the prior removes.
  // Harmonics near the bound (0.025° and 0.015°, within 0.03°), as the random rigs draw them.
  omni::testkit::SyntheticRig rig = omni::testkit::make_rig(true);
  rig.truth.encoder1.amplitude_rad = {0.025 * kDeg, 0.015 * kDeg};
  // At three distances: the camera's apparent rotation is s·α·(1 + d/Z) for an axis d from the
  // camera along its view, so targets at one distance leave the scale confounded with d.
  std::vector<omni::Rigid3d> targets;
  for (const auto& [pan, dist] : {std::pair{-30.0, 1.3}, {0.0, 2.8}, {30.0, 1.8}}) {
    targets.push_back(omni::testkit::place_targets(rig, {{pan, pan / 6}}, dist).front());
  }
  const auto readings = omni::testkit::readings_around({-30, 0, 30}, 6, 2, 3);
  std::mt19937 rng(11);
  const omni::InsideOutData data = omni::testkit::simulate_inside_out(rig, targets, readings, rng);
  REQUIRE(data.views.size() > 60);
  auto calibrate = [&](double bound_deg) {
    omni::BundleOptions opt;
    opt.harmonic_bound_rad = bound_deg * kDeg;
    opt.keep_failed = true;  // judged here by its covariance, not by the gates
    return omni::calibrate_bundle_inside_out(data, opt);
  };
  const omni::Calibration with_prior = calibrate(0.03);
  const omni::Calibration fixed = calibrate(0.0);
  for (int i = 9; i < 13; ++i) {
    CHECK(with_prior.estimated[i]);
    CHECK_FALSE(fixed.estimated[i]);
  }
  CHECK(with_prior.provenance.notes.find("pan encoder harmonics") != std::string::npos);
  // Worst |error| / σ of the pan model error over a full turn, in 10° steps.
  auto worst_z = [&](const omni::Calibration& cal, double* at_deg) {
    double worst = 0;
    for (double d = -180; d < 180; d += 10) {
      const double r = d * kDeg;
      const double e = rig.truth.encoder1.error_at(r) - cal.model.encoder1.error_at(r);
      const double z = std::abs(e) / pan_encoder_sigma(cal, r);
      if (z > worst) {
        worst = z;
        *at_deg = d;
      }
    }
    return worst;
  };
  double at_prior = 0, at_fixed = 0;
  const double z_prior = worst_z(with_prior, &at_prior);
  const double z_fixed = worst_z(fixed, &at_fixed);
  INFO("with the prior: worst " << z_prior << " sigma at " << at_prior << " deg; fixed: " << z_fixed
                                << " sigma at " << at_fixed << " deg");
  CHECK(z_prior < 3.0);
  CHECK(z_fixed > 5.0);
  // Inside the data the prior costs little: σ at 0° within 2× the fixed model's.
  CHECK(pan_encoder_sigma(with_prior, 10 * kDeg) <
        2.0 * pan_encoder_sigma(fixed, 10 * kDeg) + 0.0005 * kDeg);
}

TEST_CASE("bundle calibration refuses unobservable data with a reason") {
  const omni::testkit::SyntheticRig rig = omni::testkit::make_rig(false);
  std::mt19937 rng(2);
  const auto targets = omni::testkit::place_targets(rig, {{0, 0}}, 2.0);
  auto expect_refusal = [](const omni::InsideOutData& d, const std::string& phrase) {
    try {
      omni::calibrate_bundle_inside_out(d, {}, nullptr, nullptr);
      FAIL("expected CalibrationError containing '" << phrase << "'");
    } catch (const omni::CalibrationError& e) {
      INFO(e.what());
      CHECK(std::string(e.what()).find(phrase) != std::string::npos);
    }
  };
  SECTION("one static pose") {
    std::vector<std::pair<double, double>> readings(20, {0.0, 0.0});
    expect_refusal(omni::testkit::simulate_inside_out(rig, targets, readings, rng),
                   "one static pose");
  }
  SECTION("too small a tilt range") {
    std::vector<std::pair<double, double>> readings;
    for (double p = -8; p <= 8; p += 1) readings.emplace_back(p, 0.0);
    readings.emplace_back(0.0, 1.0);
    expect_refusal(omni::testkit::simulate_inside_out(rig, targets, readings, rng),
                   "axis 2 (tilt) turns only");
  }
  SECTION("too few views") {
    std::vector<std::pair<double, double>> readings{{-8, -5}, {8, 5}, {0, 0}};
    expect_refusal(omni::testkit::simulate_inside_out(rig, targets, readings, rng),
                   "too few views");
  }
}
