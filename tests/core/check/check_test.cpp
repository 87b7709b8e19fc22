// The interim check's arithmetic (d, U, E_n, verdict), frame averaging, the check targets file,
// the append-only check log, SHA-256, and the drift model's geometry.
#include <unistd.h>

#include <Eigen/Geometry>
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <random>

#include "core/check/check.hpp"
#include "core/check/check_log.hpp"
#include "core/common/error.hpp"
#include "core/io/atomic_file.hpp"
#include "core/io/sha256.hpp"
#include "core/sim/drift.hpp"
#include "core/sim/random_rig.hpp"
#include "core/sim/rig.hpp"
#include "tests/support/test_files.hpp"

using namespace omni;
using namespace omni::check;
namespace fs = std::filesystem;

namespace {

fs::path temp_dir(const std::string& name) { return test::fresh_dir("omni_check_", name); }

MeasuredPoint point(const Eigen::Vector3d& p, double sigma_pose, double sigma_cal = 0) {
  MeasuredPoint m;
  m.p_in_ref = p;
  m.covariance_pose_m2 = Eigen::Matrix3d::Identity() * sigma_pose * sigma_pose;
  m.covariance_calibration_m2 = Eigen::Matrix3d::Identity() * sigma_cal * sigma_cal;
  m.covariance_m2 = m.covariance_pose_m2 + m.covariance_calibration_m2;
  return m;
}

CheckTargets two_targets() {
  CheckTargets t;
  t.calibration_sha256 = std::string(64, 'a');
  CheckTarget a;
  a.name = "a";
  a.p_in_ref_m = {1.0, 0.0, 2.0};
  a.covariance_m2 = Eigen::Matrix3d::Identity() * 1e-10;  // 10 µm σ per axis
  CheckTarget b = a;
  b.name = "b";
  b.p_in_ref_m = {-1.0, 0.1, 2.0};
  t.targets = {a, b};
  return t;
}

}  // namespace

TEST_CASE("SHA-256 of the FIPS 180-4 examples", "[check][sha256]") {
  CHECK(io::sha256_hex("") == "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  CHECK(io::sha256_hex("abc") ==
        "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  CHECK(io::sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq") ==
        "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  CHECK(io::sha256_hex(std::string(1000000, 'a')) ==
        "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
  // Lengths around the padding boundary (55, 56, 64 bytes) differ from each other.
  CHECK(io::sha256_hex(std::string(55, 'x')) != io::sha256_hex(std::string(56, 'x')));
  CHECK(io::sha256_hex(std::string(64, 'x')).size() == 64);
}

TEST_CASE("combine_frames averages the random part, not the calibration's", "[check]") {
  std::vector<MeasuredPoint> f;
  for (int i = 0; i < 4; ++i) f.push_back(point({1.0 + i * 1e-5, 0, 2}, 20e-6, 30e-6));
  const CombinedPoint c = combine_frames(f);
  CHECK(c.frames == 4);
  CHECK(c.p_in_ref_m.x() == Approx(1.0 + 1.5e-5).epsilon(1e-12));
  CHECK(c.random_m2(0, 0) == Approx(20e-6 * 20e-6 / 4));
  CHECK(c.calibration_m2(0, 0) == Approx(30e-6 * 30e-6));
  f[2].status = MeasureStatus::kNotVisible;
  CHECK_THROWS_AS(combine_frames(f), InvalidArgument);
  CHECK_THROWS_AS(combine_frames({}), InvalidArgument);
}

TEST_CASE("evaluate_check: d, U = k·sqrt(tr Σ_d), E_n and the tolerance", "[check]") {
  const CheckTargets t = two_targets();
  CheckOptions o;
  o.tolerance_m = 0.1e-3;
  SECTION("inside both criteria") {
    std::vector<TargetObservation> obs = {{"a", {point({1.0 + 20e-6, 0, 2}, 10e-6)}, ""},
                                          {"b", {point({-1.0, 0.1, 2}, 10e-6)}, ""}};
    const CheckResult r = evaluate_check(t, obs, o, 1.7e9);
    REQUIRE(r.targets.size() == 2);
    CHECK(r.pass);
    const TargetResult& a = r.targets[0];
    CHECK(a.abs_d_m == Approx(20e-6));
    // Σ_d = (1e-10 + 1e-10)·I: U = 2·sqrt(6e-10)
    CHECK(a.u_m == Approx(2 * std::sqrt(6e-10)));
    CHECK(a.en == Approx(20e-6 / (2 * std::sqrt(6e-10))));
    CHECK(a.nees == Approx(20e-6 * 20e-6 / 2e-10));
    CHECK(r.reason == "all 2 targets pass");
  }
  SECTION("a deviation beyond U fails E_n; beyond the tolerance fails it too") {
    std::vector<TargetObservation> obs = {{"a", {point({1.0 + 60e-6, 0, 2}, 10e-6)}, ""},
                                          {"b", {point({-1.0 + 0.2e-3, 0.1, 2}, 1e-3)}, ""}};
    const CheckResult r = evaluate_check(t, obs, o, 0);
    CHECK_FALSE(r.pass);
    CHECK_FALSE(r.targets[0].pass);  // E_n = 60 / 49 > 1
    CHECK(r.targets[0].within_tolerance);
    CHECK(r.targets[0].message.find("E_n") != std::string::npos);
    CHECK_FALSE(r.targets[1].pass);  // E_n small (σ 1 mm) but |d| 0.2 mm > 0.1 mm
    CHECK(r.targets[1].en < 1);
    CHECK_FALSE(r.targets[1].within_tolerance);
    CHECK(r.reason.find("2 of 2 targets fail") != std::string::npos);
  }
  SECTION("a target not measured fails the check, with the reason") {
    std::vector<TargetObservation> obs = {{"a", {point({1.0, 0, 2}, 10e-6)}, ""},
                                          {"b", {}, "target not in view"}};
    const CheckResult r = evaluate_check(t, obs, o, 0);
    CHECK_FALSE(r.pass);
    CHECK_FALSE(r.targets[1].measured);
    CHECK(r.targets[1].message == "not measured: target not in view");
    const CheckResult missing = evaluate_check(t, {obs[0]}, o, 0);
    CHECK_FALSE(missing.pass);
    CHECK(missing.targets[1].message == "not measured: no observation");
  }
  SECTION("independent references add the measurement's calibration part") {
    CheckTargets ind = t;
    ind.targets[0].independent = true;
    std::vector<TargetObservation> obs = {{"a", {point({1.0, 0, 2}, 10e-6, 40e-6)}, ""},
                                          {"b", {point({-1.0, 0.1, 2}, 10e-6, 40e-6)}, ""}};
    const CheckResult r = evaluate_check(ind, obs, o, 0);
    CHECK(r.targets[0].covariance_d_m2(0, 0) == Approx(1e-10 + 1e-10 + 16e-10));
    CHECK(r.targets[1].covariance_d_m2(0, 0) == Approx(2e-10));
  }
  SECTION("bad input") {
    CHECK_THROWS_AS(evaluate_check(t, {{"zzz", {}, "x"}}, o, 0), InvalidArgument);
    CheckOptions bad;
    CHECK_THROWS_AS(evaluate_check(t, {}, bad, 0), InvalidArgument);
  }
}

TEST_CASE("E_n's false-alarm rate for honest covariances is at most that of k = 2 in 1-D",
          "[check]") {
  // d ~ N(0, Σ_d): P(|d| > 2·sqrt(tr Σ_d)) is 0.74 % for isotropic Σ_d and 4.55 % when one
  // direction dominates (then it is the 1-D k = 2 interval). Drawn, not assumed.
  std::mt19937 rng(7);
  std::normal_distribution<double> n01;
  for (const Eigen::Vector3d& sig :
       {Eigen::Vector3d(10e-6, 10e-6, 10e-6), Eigen::Vector3d(1e-6, 1e-6, 50e-6)}) {
    CheckTargets t;
    t.calibration_sha256 = "x";
    CheckTarget a;
    a.name = "a";
    a.covariance_m2 = sig.cwiseProduct(sig).asDiagonal();
    a.covariance_m2 *= 0.5;
    t.targets = {a};
    CheckOptions o;
    o.tolerance_m = 1.0;
    int fails = 0;
    const int n = 20000;
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d d(sig.x() * n01(rng), sig.y() * n01(rng), sig.z() * n01(rng));
      MeasuredPoint m = point(d, 0);
      m.covariance_pose_m2 = a.covariance_m2;
      if (!evaluate_check(t, {{"a", {m}, ""}}, o, 0).pass) ++fails;
    }
    const double rate = static_cast<double>(fails) / n;
    INFO("sigma " << sig.transpose() << ": false-alarm rate " << rate);
    CHECK(rate < 0.05);
    CHECK(rate > 0.004);
  }
}

TEST_CASE("check targets file: round trip and named errors", "[check][format]") {
  const fs::path d = temp_dir("targets");
  const std::string path = (d / "targets.json").string();
  CheckTargets t = two_targets();
  t.targets[1].independent = true;
  t.targets[0].frames = 8;
  t.recorded_utc = "2026-12-17T10:00:00Z";
  save_check_targets(t, path);
  const CheckTargets back = load_check_targets(path);
  REQUIRE(back.targets.size() == 2);
  CHECK(back.targets[0].p_in_ref_m == t.targets[0].p_in_ref_m);
  CHECK(back.targets[0].covariance_m2.isApprox(t.targets[0].covariance_m2, 1e-15));
  CHECK(back.targets[0].frames == 8);
  CHECK(back.targets[1].independent);
  CHECK(back.calibration_sha256 == t.calibration_sha256);

  const auto refused = [&](const std::string& text, const std::string& field) {
    io::write_file_atomic(path, text);
    try {
      (void)load_check_targets(path);
      FAIL("accepted: " << text);
    } catch (const FormatError& e) {
      INFO(e.what());
      CHECK(e.field() == field);
    }
  };
  const std::string head = R"({"format": "omnimeter.check_targets", "version": 1, )";
  const std::string cov = R"("covariance_mm2": [[1e-4,0,0],[0,1e-4,0],[0,0,1e-4]])";
  refused(head + R"("targets": []})", "targets");
  refused(head + R"("calibration_sha256": "x", "targets": [{"name": "a", "p_mm": [1,2], )" + cov +
              "}]}",
          "targets[0].p_mm");
  refused(head + R"("calibration_sha256": "x", "targets": [{"name": "a", "p_mm": [1,2,3], )" + cov +
              R"(}, {"name": "a", "p_mm": [1,2,3], )" + cov + "}]}",
          "targets[1].name");
  refused(head + R"("calibration_sha256": "x", "targets": [{"name": "a", "p_mm": [1,2,3], )" +
              R"("covariance_mm2": [[1e-4,0,0],[0,-1e-4,0],[0,0,1e-4]]}]})",
          "targets[0].covariance_mm2");
  refused(head + R"("targets": [{"name": "a", "p_mm": [1,2,3], )" + cov + "}]}",
          "calibration_sha256");
}

TEST_CASE("check log: appended, never rewritten, torn lines reported", "[check][log]") {
  const fs::path d = temp_dir("log");
  const std::string path = (d / "log.jsonl").string();
  const CheckTargets t = two_targets();
  CheckOptions o;
  o.tolerance_m = 0.1e-3;
  std::vector<TargetObservation> good = {{"a", {point({1.0, 0, 2}, 10e-6)}, ""},
                                         {"b", {point({-1.0, 0.1, 2}, 10e-6)}, ""}};
  std::vector<TargetObservation> bad = {{"a", {point({1.0 + 1e-3, 0, 2}, 10e-6)}, ""},
                                        {"b", {}, "not in view"}};
  CheckResult r1 = evaluate_check(t, good, o, 1.0e9);
  r1.session = "s.json";
  append_check_log(path, r1);
  append_check_log(path, evaluate_check(t, bad, o, 1.0e9 + 60));
  const std::string before = io::read_file(path);
  { std::ofstream(path, std::ios::app) << R"({"format": "omnimeter.check", "ver)"; }  // a crash
  append_check_log(path, evaluate_check(t, good, o, 1.0e9 + 120));
  const std::string after = io::read_file(path);
  CHECK(after.compare(0, before.size(), before) == 0);  // the earlier lines are untouched
  const CheckLog log = read_check_log(path);
  REQUIRE(log.checks.size() == 3);
  REQUIRE(log.damaged.size() == 1);
  CHECK(log.damaged[0].rfind("line 3:", 0) == 0);
  CHECK(log.checks[0].pass);
  CHECK(log.checks[0].session == "s.json");
  CHECK_FALSE(log.checks[1].pass);
  CHECK(log.checks[1].targets[0].abs_d_m == Approx(1e-3));
  CHECK_FALSE(log.checks[1].targets[1].measured);
  CHECK(log.checks[2].time_unix_s == 1.0e9 + 120);
  io::write_file_atomic(path, "garbage\n");
  CHECK_THROWS_AS(read_check_log(path), FormatError);
}

TEST_CASE("drift model: temperature profile and the apparent displacement", "[check][drift]") {
  sim::DriftModel d;
  d.reference_degc = 20;
  d.temperature_s_degc = {{0, 20}, {1800, 30}};
  d.camera_translation_m_per_degc = {5e-6, 0, 0};
  CHECK(d.temperature_at(-5) == 20);
  CHECK(d.temperature_at(900) == Approx(25));
  CHECK(d.temperature_at(5000) == 30);
  const sim::Rig rig = sim::load_default_rig();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> ang(-0.6, 0.6);
  for (int i = 0; i < 10; ++i) {
    const double pan = ang(rng), tilt = ang(rng) / 2;
    const Eigen::Vector3d p = rig.stage.ref_from_cam(pan, tilt) * Eigen::Vector3d(0.1, -0.05, 1.5);
    // A camera translation δ on the head moves every measured point by R(pan, tilt)·δ: |δ|.
    CHECK(sim::apparent_displacement(d, rig.stage, pan, tilt, p, 1800).norm() ==
          Approx(50e-6).epsilon(1e-6));
    CHECK(sim::apparent_displacement(d, rig.stage, pan, tilt, p, 0).norm() < 1e-12);
  }
  // An axis moving moves the points seen away from zero angles; at zero pan axis 1 does not.
  sim::DriftModel a;
  a.temperature_s_degc = {{0, 20}, {60, 30}};
  a.axis1_point_m_per_degc = {5e-6, 0, 0};
  const Eigen::Vector3d p0 = rig.stage.ref_from_cam(0, 0) * Eigen::Vector3d(0, 0, 2);
  CHECK(sim::apparent_displacement(a, rig.stage, 0, 0, p0, 60).norm() < 1e-12);
  const Eigen::Vector3d p1 = rig.stage.ref_from_cam(0.5, 0) * Eigen::Vector3d(0, 0, 2);
  CHECK(sim::apparent_displacement(a, rig.stage, 0.5, 0, p1, 60).norm() > 10e-6);
}

TEST_CASE("rig file: the drift block round-trips and bad values are named", "[check][drift]") {
  sim::Rig rig = sim::load_default_rig();
  sim::DriftModel d;
  d.reference_degc = 21;
  d.temperature_s_degc = {{0, 21}, {600, 22}, {1800, 25}};
  d.axis1_point_m_per_degc = {1e-6, 2e-6, 3e-6};
  d.camera_rotation_rad_per_degc = {0, 1e-6, 0};
  rig.drift = d;
  const fs::path dir = temp_dir("rig");
  const std::string path = (dir / "rig.json").string();
  sim::save_rig_with_target(rig, path);  // the target file beside it
  const sim::Rig back = sim::load_rig(path);
  REQUIRE(back.drift);
  CHECK(back.drift->temperature_s_degc == d.temperature_s_degc);
  CHECK(back.drift->axis1_point_m_per_degc.isApprox(d.axis1_point_m_per_degc, 1e-12));
  CHECK(back.drift->camera_rotation_rad_per_degc.isApprox(d.camera_rotation_rad_per_degc, 1e-12));
  nlohmann::json j = sim::rig_to_json(back);
  j["drift"]["temperature_degc"] = {{0, 20}, {0, 21}};
  io::write_file_atomic(path, j.dump());
  try {
    (void)sim::load_rig(path);
    FAIL("decreasing times accepted");
  } catch (const FormatError& e) {
    CHECK(e.field() == "drift.temperature_degc[1]");
  }
}
