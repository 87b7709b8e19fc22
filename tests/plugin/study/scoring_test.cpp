// The study's scoring (plugin/study/scoring.hpp) on hand-made cases whose answers are known.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <random>

#include <Eigen/Cholesky>

#include "core/common/error.hpp"
#include "plugin/study/scoring.hpp"
#include "plugin/study/study.hpp"

using omni::study::ErrorStats;
using omni::study::fit_length_line;
using omni::study::NeesStats;

TEST_CASE("error statistics of hand-made signed errors", "[study][scoring]") {
  ErrorStats s;
  CHECK(s.mean_abs_mm() == 0);
  CHECK(s.rms_mm() == 0);
  for (double e : {0.001, -0.003, 0.002, -0.002}) s.add(e);  // metres
  CHECK(s.size() == 4);
  CHECK(s.mean_abs_mm() == Approx(2.0));
  CHECK(s.max_abs_mm() == Approx(3.0));
  CHECK(s.rms_mm() == Approx(std::sqrt((1.0 + 9.0 + 4.0 + 4.0) / 4.0)));
}

TEST_CASE("NEES, coverage and the rms ratio of hand-made points", "[study][scoring]") {
  NeesStats s;
  // σ = 1 mm on every axis: eᵀΣ⁻¹e = |e|² / 1e-6.
  const Eigen::Matrix3d cov = 1e-6 * Eigen::Matrix3d::Identity();
  s.add(Eigen::Vector3d(0.001, 0, 0), cov);          // 1
  s.add(Eigen::Vector3d(0.001, 0.001, 0.001), cov);  // 3
  s.add(Eigen::Vector3d(0.002, 0.002, 0), cov);      // 8: outside the 95 % ellipsoid (7.81)
  s.add(Eigen::Vector3d(0, 0, 0.002), cov);          // 4
  REQUIRE(s.size() == 4);
  CHECK(s.nees[0] == Approx(1.0));
  CHECK(s.nees[2] == Approx(8.0));
  CHECK(s.mean() == Approx((1.0 + 3.0 + 8.0 + 4.0) / 4.0));
  CHECK(s.coverage95() == Approx(0.75));
  // rms error per axis √(16e-6/12) over predicted σ 1e-3.
  CHECK(s.rms_ratio() == Approx(std::sqrt(16.0 / 12.0)));
  // An anisotropic Σ weighs each axis by its own σ.
  NeesStats a;
  a.add(Eigen::Vector3d(0.002, 0.002, 0), Eigen::Vector3d(4e-6, 1e-6, 1e-6).asDiagonal());
  CHECK(a.nees[0] == Approx(1.0 + 4.0));
  // A covariance that is not positive definite, or a non-finite error, is skipped.
  a.add(Eigen::Vector3d(0.001, 0, 0), Eigen::Matrix3d::Zero());
  a.add(Eigen::Vector3d(std::nan(""), 0, 0), cov);
  CHECK(a.size() == 1);
  CHECK(NeesStats{}.coverage95() == 0);
}

TEST_CASE("the A + L/K line of hand-made length errors", "[study][scoring]") {
  // |Δl| = 0.01 mm + L/50000 exactly, plus one point 0.005 mm above the line.
  const std::vector<double> l = {0.5, 1.0, 1.5, 2.0};
  std::vector<double> dl;
  for (double x : l) dl.push_back(1e-5 + x / 50000.0);
  const auto exact = fit_length_line(l, dl);
  CHECK(exact.k == Approx(50000.0));
  CHECK(exact.a_mm == Approx(0.01));
  dl[1] = -(dl[1] + 5e-6);  // the sign does not matter, the size does
  const auto bumped = fit_length_line(l, dl);
  CHECK(bumped.a_mm > 0.01);
  // Errors that do not grow with length: K is infinite, A the largest error.
  const auto flat = fit_length_line(l, {2e-5, 1e-5, 2e-5, 1e-5});
  CHECK(flat.k == std::numeric_limits<double>::infinity());
  CHECK(flat.a_mm == Approx(0.02));
  CHECK(fit_length_line({}, {}).a_mm == 0);
}

namespace {

constexpr int kP = omni::Calibration::kNumParameters;
using Square = Eigen::Matrix<double, kP, kP>;

// Points whose errors share δ ~ N(0, S) through J_i, plus their own noise D_i, with the honest
// Σ_i = J_i S J_iᵀ + D_i.
struct SharedPoints {
  Square s;
  omni::study::MethodScore m;
  std::vector<Eigen::Matrix3d> own;
};

SharedPoints shared_points(int n, std::mt19937* rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  SharedPoints p;
  Square root;
  for (int r = 0; r < kP; ++r)
    for (int c = 0; c < kP; ++c) root(r, c) = (c <= r ? g(*rng) : 0.0);
  p.s = 1e-8 * root * root.transpose();
  for (int i = 0; i < n; ++i) {
    Eigen::Matrix<double, 3, kP> j;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < kP; ++c) j(r, c) = g(*rng);
    p.own.push_back(1e-8 * (1.0 + i % 5) * Eigen::Matrix3d::Identity());
    p.m.calibration_jacobians.push_back(j);
    p.m.point_covariances.push_back(j * p.s * j.transpose() + p.own.back());
  }
  return p;
}

// The spread of the NEES mean over many draws when point i's error comes from calibration
// i % calibrations, each drawing its own δ (mean through *avg).
double drawn_spread(const SharedPoints& p, int calibrations, std::mt19937* rng, double* avg) {
  std::normal_distribution<double> g(0.0, 1.0);
  const Eigen::LLT<Square> ls(p.s);
  const size_t n = p.own.size();
  const int draws = 4000;
  double sum = 0, sum2 = 0;
  for (int d = 0; d < draws; ++d) {
    std::vector<Eigen::Matrix<double, kP, 1>> delta(calibrations);
    for (auto& dc : delta) {
      Eigen::Matrix<double, kP, 1> z;
      for (int k = 0; k < kP; ++k) z[k] = g(*rng);
      dc = ls.matrixL() * z;
    }
    double mean = 0;
    for (size_t i = 0; i < n; ++i) {
      const Eigen::Vector3d eps(g(*rng), g(*rng), g(*rng));
      const Eigen::Vector3d e = p.m.calibration_jacobians[i] * delta[i % calibrations] +
                                p.own[i].diagonal().cwiseSqrt().cwiseProduct(eps);
      mean += e.dot(p.m.point_covariances[i].inverse() * e) / static_cast<double>(n);
    }
    sum += mean;
    sum2 += mean * mean;
  }
  *avg = sum / draws;
  return std::sqrt(sum2 / draws - *avg * *avg);
}

}  // namespace

TEST_CASE("the NEES mean's spread when points share one calibration's error", "[study][scoring]") {
  std::mt19937 rng(7);
  const int n = 40;
  const SharedPoints p = shared_points(n, &rng);
  const double predicted = omni::study::nees_mean_sigma_shared(p.m, p.s);
  // Shared error makes the spread larger than independent points' √(6/n).
  CHECK(predicted > 1.5 * std::sqrt(6.0 / n));
  double avg = 0;
  const double sd = drawn_spread(p, 1, &rng, &avg);
  INFO("NEES mean " << avg << ", spread " << sd << " against predicted " << predicted);
  CHECK(avg == Approx(3.0).margin(0.1));
  CHECK(sd == Approx(predicted).epsilon(0.08));
  // No shared error: the independent √(6/n).
  CHECK(omni::study::nees_mean_sigma_shared(p.m, Square::Zero()) == Approx(std::sqrt(6.0 / n)));
}

TEST_CASE("the NEES mean's spread when points come from several independent calibrations",
          "[study][scoring]") {
  // The same points, point i measured with calibration i % 4 (each its own δ, one S): only
  // pairs of one calibration share an error.
  std::mt19937 rng(11);
  const int n = 40, calibrations = 4;
  const SharedPoints p = shared_points(n, &rng);
  std::vector<omni::study::MethodScore> groups(calibrations);
  for (int i = 0; i < n; ++i) {
    groups[i % calibrations].calibration_jacobians.push_back(p.m.calibration_jacobians[i]);
    groups[i % calibrations].point_covariances.push_back(p.m.point_covariances[i]);
  }
  const std::vector<const Square*> s(calibrations, &p.s);
  const double predicted = omni::study::nees_mean_sigma_shared(groups, s);
  const double one = omni::study::nees_mean_sigma_shared(p.m, p.s);
  CHECK(predicted < 0.75 * one);
  CHECK(predicted > std::sqrt(6.0 / n));
  double avg = 0;
  const double sd = drawn_spread(p, calibrations, &rng, &avg);
  INFO("NEES mean " << avg << ", spread " << sd << " against predicted " << predicted
                    << " (one calibration: " << one << ")");
  CHECK(avg == Approx(3.0).margin(0.1));
  CHECK(sd == Approx(predicted).epsilon(0.08));
}

TEST_CASE("the study's calibration repeats are checked against its measurement repeats",
          "[study][options]") {
  omni::study::StudyOptions o;
  o.experiment = "RANDOM";
  o.measure_repeats = 10;
  o.calibration_repeats = 5;
  CHECK_NOTHROW(o.check());
  o.calibration_repeats = 10;
  CHECK_NOTHROW(o.check());
  o.calibration_repeats = 11;  // a calibration no repetition would measure with
  CHECK_THROWS_AS(o.check(), omni::InvalidArgument);
  CHECK_THROWS_WITH(o.check(), Catch::Contains("calibration_repeats"));
  o.calibration_repeats = 0;
  CHECK_THROWS_AS(o.check(), omni::InvalidArgument);
}

TEST_CASE("the study's points per test are for random rigs and bounded", "[study][options]") {
  omni::study::StudyOptions o;
  o.experiment = "RANDOM";
  o.points_per_test = 290;
  CHECK_NOTHROW(o.check());
  o.points_per_test = -1;
  CHECK_THROWS_WITH(o.check(), Catch::Contains("points_per_test"));
  o.points_per_test = 10001;
  CHECK_THROWS_WITH(o.check(), Catch::Contains("points_per_test"));
  o.points_per_test = 290;
  o.experiment = "T2";  // one rig's experiment is repeated with --seeds
  CHECK_THROWS_WITH(o.check(), Catch::Contains("points_per_test is for RANDOM only"));
}

namespace {

// A score of n random points and distances (errors of a few tenths of a mm, Σ_p of (0.05 mm)²),
// with some counts.
omni::study::MethodScore random_score(std::mt19937_64* rng, int n) {
  std::normal_distribution<double> z(0, 1);
  omni::study::MethodScore m;
  for (int i = 0; i < n; ++i) {
    m.distance.add(1e-4 * z(*rng));
    m.xyz.add(1e-4 * z(*rng));
    m.nees.add(Eigen::Vector3d(z(*rng), z(*rng), z(*rng)) * 5e-5,
               Eigen::Matrix3d::Identity() * 2.5e-9 * (1 + 0.1 * i));
  }
  m.silent_failures = n % 3;
  m.over_5_sigma = n % 2;
  m.over_1_mm = n % 5;
  m.failed_frames = n % 7;
  return m;
}

}  // namespace

TEST_CASE("a score pooled rig by rig is the score of all its points, also through JSON",
          "[study][checkpoint]") {
  std::mt19937_64 rng(11);
  const omni::study::MethodScore a = random_score(&rng, 17), b = random_score(&rng, 29);
  omni::study::MethodScore pooled, through_json;
  omni::study::append_score(a, &pooled);
  omni::study::append_score(b, &pooled);
  for (const auto* m : {&a, &b}) {
    // As a checkpoint file holds it: dumped to text and parsed again.
    const nlohmann::json j = nlohmann::json::parse(omni::study::score_to_json(*m).dump());
    omni::study::append_score(omni::study::score_from_json(j, "rig-1.json", "pooled.x/T2"),
                              &through_json);
  }
  REQUIRE(pooled.nees.size() == 46);
  CHECK(pooled.silent_failures == a.silent_failures + b.silent_failures);
  // Bit for bit: the resumed study's pooled figures are the uninterrupted one's.
  CHECK(through_json.distance.errors_m == pooled.distance.errors_m);
  CHECK(through_json.xyz.errors_m == pooled.xyz.errors_m);
  CHECK(through_json.nees.nees == pooled.nees.nees);
  CHECK(through_json.nees.predicted_m2 == pooled.nees.predicted_m2);
  CHECK(through_json.nees.error_m2 == pooled.nees.error_m2);
  CHECK(through_json.nees.mean() == pooled.nees.mean());
  CHECK(through_json.failed_frames == pooled.failed_frames);
  CHECK(through_json.over_1_mm == pooled.over_1_mm);
}

TEST_CASE("a damaged score in a checkpoint is refused naming the file and the field",
          "[study][checkpoint]") {
  std::mt19937_64 rng(12);
  nlohmann::json j = omni::study::score_to_json(random_score(&rng, 3));
  j["nees"][1] = "x";
  CHECK_THROWS_WITH(omni::study::score_from_json(j, "rig-4.json", "pooled.bundle/T2"),
                    Catch::Contains("rig-4.json") && Catch::Contains("pooled.bundle/T2.nees[1]"));
  j = omni::study::score_to_json(random_score(&rng, 3));
  j.erase("failed_frames");
  CHECK_THROWS_AS(omni::study::score_from_json(j, "rig-4.json", "pooled.bundle/T2"),
                  omni::FormatError);
  CHECK_THROWS_WITH(omni::study::score_from_json(j, "rig-4.json", "pooled.bundle/T2"),
                    Catch::Contains("failed_frames"));
}

TEST_CASE("the study's checkpoint folder is for random rigs", "[study][options]") {
  omni::study::StudyOptions o;
  o.experiment = "RANDOM";
  o.checkpoint_dir = "ck";
  CHECK_NOTHROW(o.check());
  o.experiment = "T2";
  CHECK_THROWS_WITH(o.check(), Catch::Contains("checkpoint"));
}

TEST_CASE("a rig's calibrations are added only while its NEES spread is above the target",
          "[study][adaptive]") {
  using omni::study::calibrations_needed;
  CHECK(calibrations_needed(10, {0.15, 0.25}, 0.25, 40) == 10);          // met on both tests
  CHECK(calibrations_needed(10, {0.15, std::nan("")}, 0.25, 40) == 10);  // refused: no judge
  CHECK(calibrations_needed(40, {0.15, 0.5}, 0.25, 40) == 40);           // at the cap
  // σ² falling as 1/C: 0.5 → 0.25 takes 4× the calibrations, the worse test deciding.
  CHECK(calibrations_needed(10, {0.5, 0.3}, 0.25, 100) == 40);
  CHECK(calibrations_needed(10, {0.5, 0.3}, 0.25, 30) == 30);      // capped
  CHECK(calibrations_needed(10, {0.2501, 0.1}, 0.25, 100) == 11);  // at least one more
  CHECK(calibrations_needed(10, {1e300, 0.1}, 0.25, 100) == 100);  // no overflow
}

namespace {

// The NEES mean's spread of a rig whose test has the points of `one` per repetition, repeated
// max(least, c) times, repetition k measured with calibration k mod c (each of covariance s).
double rig_spread(const SharedPoints& one, int least, int c) {
  std::vector<omni::study::MethodScore> groups(c);
  const int repeats = std::max(least, c);
  for (int k = 0; k < repeats; ++k) {
    omni::study::MethodScore& g = groups[k % c];
    for (size_t i = 0; i < one.own.size(); ++i) {
      g.calibration_jacobians.push_back(one.m.calibration_jacobians[i]);
      g.point_covariances.push_back(one.m.point_covariances[i]);
    }
  }
  const std::vector<const Square*> s(c, &one.s);
  return omni::study::nees_mean_sigma_shared(groups, s);
}

}  // namespace

TEST_CASE("added calibrations bring a rig's NEES spread to the target, not far beyond it",
          "[study][adaptive]") {
  // As the study grows a rig: a test of 10 points repeated at least 8 times and once per
  // calibration, from 2 calibrations; the spread computed exactly, not modelled.
  std::mt19937 rng(5);
  const SharedPoints one = shared_points(10, &rng);
  const int least = 8;
  const double start = rig_spread(one, least, 2);
  REQUIRE(start > 2 * std::sqrt(6.0 / (10 * least)));  // the shared part dominates
  for (double ratio : {0.7, 0.5, 0.3}) {
    const double target = ratio * start;
    int c = 2, steps = 0;
    for (int next = 0; (next = omni::study::calibrations_needed(c, {rig_spread(one, least, c)},
                                                                target, 100)) != c;) {
      c = next;
      ++steps;
    }
    int fewest = 2;  // the fewest calibrations that meet the target, by trying every count
    while (rig_spread(one, least, fewest) > target) ++fewest;
    INFO("target " << target << ": " << c << " calibrations in " << steps
                   << " steps, the fewest that meet it " << fewest);
    CHECK(rig_spread(one, least, c) <= target);
    CHECK(steps <= 3);
    CHECK(c <= fewest * 1.5 + 1);
  }
}

TEST_CASE("the adaptive calibration count is for random rigs and bounded", "[study][options]") {
  omni::study::StudyOptions o;
  o.experiment = "RANDOM";
  o.measure_repeats = 10;
  o.calibration_repeats = 10;
  o.nees_spread_target = 0.25;
  o.max_calibration_repeats = 40;
  CHECK_NOTHROW(o.check());
  o.max_calibration_repeats = 9;  // below the first count
  CHECK_THROWS_WITH(o.check(), Catch::Contains("max_calibration_repeats"));
  o.max_calibration_repeats = 101;
  CHECK_THROWS_WITH(o.check(), Catch::Contains("max_calibration_repeats"));
  o.max_calibration_repeats = 40;
  o.nees_spread_target = -0.1;
  CHECK_THROWS_WITH(o.check(), Catch::Contains("nees_spread_target"));
  o.nees_spread_target = std::nan("");
  CHECK_THROWS_WITH(o.check(), Catch::Contains("nees_spread_target"));
  o.nees_spread_target = 0.25;
  o.experiment = "T2";
  CHECK_THROWS_WITH(o.check(), Catch::Contains("nees_spread_target is for RANDOM only"));
}
