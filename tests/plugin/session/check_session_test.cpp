// Interim checks through the session (docs/checks.md): recording references, checks that pass and
// fail, the flag every point carries after a failed check until one passes, scheduled checks, the
// append-only log, refusals; and the simulated rig whose drift the check sees in rendered images.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/check/check_log.hpp"
#include "core/io/atomic_file.hpp"
#include "core/io/sha256.hpp"
#include "core/sim/rig.hpp"
#include "plugin/session/rig_instrument.hpp"
#include "plugin/session/session.hpp"
#include "tests/support/test_files.hpp"

namespace fs = std::filesystem;
using omni::check::CheckResult;

namespace {

using omni::test::source_path;

fs::path fresh_dir(const std::string& name) {
  return omni::test::fresh_dir("omni_check_session_", name);
}

// The fake checks session copied into `dir` (its calibration beside it), with `edit` applied.
std::string fake_session(const fs::path& dir,
                         const std::function<void(nlohmann::json&)>& edit = {}) {
  fs::copy_file(source_path("tests/plugin/data/fake-calibration.json"),
                dir / "fake-calibration.json", fs::copy_options::overwrite_existing);
  nlohmann::json j = nlohmann::json::parse(
      omni::io::read_file(source_path("tests/plugin/data/fake-checks-session.json")));
  if (edit) edit(j);
  const std::string path = (dir / "session.json").string();
  omni::io::write_file_atomic(path, j.dump(1));
  return path;
}

int log_lines(const fs::path& p) {
  if (!fs::exists(p)) return 0;
  std::ifstream in(p);
  int n = 0;
  for (std::string l; std::getline(in, l);) n += l.empty() ? 0 : 1;
  return n;
}

}  // namespace

TEST_CASE("checks on the fake: record, pass, fail, flag until a check passes", "[checks]") {
  const fs::path dir = fresh_dir("fake");
  auto s = omni::open_session(fake_session(dir));
  REQUIRE(s->config().checks);
  // No references yet: the check says how to make them.
  CHECK_THROWS_WITH(s->check(), Catch::Contains("--record"));
  const omni::check::CheckTargets t =
      s->record_check_targets((dir / "fake-check-targets.json").string(), 8);
  REQUIRE(t.targets.size() == 2);
  CHECK(t.calibration_sha256 == omni::io::sha256_file((dir / "fake-calibration.json").string()));
  CHECK(t.targets[0].p_in_ref_m.isApprox(Eigen::Vector3d(-0.4, 0, 1.95), 1e-4));
  CHECK(std::sqrt(t.targets[0].covariance_m2(0, 0)) == Approx(10e-6 / std::sqrt(8.0)));

  const CheckResult ok = s->check();
  CHECK(ok.pass);
  CHECK_FALSE(s->check_failed());
  CHECK_FALSE(s->measure_at({0.1, -0.05, 2.0}).in_ref.check_failed);

  // The references say c1 is 0.5 mm from where it is: the check fails and flags what follows.
  omni::check::CheckTargets moved = t;
  moved.targets[0].p_in_ref_m.x() += 0.5e-3;
  omni::check::save_check_targets(moved, (dir / "fake-check-targets.json").string());
  const CheckResult bad = s->check();
  CHECK_FALSE(bad.pass);
  CHECK_FALSE(bad.targets[0].pass);
  CHECK(bad.targets[0].abs_d_m == Approx(0.5e-3).margin(0.05e-3));
  CHECK(bad.targets[1].pass);
  CHECK(s->check_failed());
  for (int i = 0; i < 3; ++i) CHECK(s->measure_at({0.1, -0.05, 2.0}).in_ref.check_failed);
  // The check returned the stage where it aimed before: measuring in place still sees the target.
  CHECK(s->measure_point().in_ref.check_failed);

  omni::check::save_check_targets(t, (dir / "fake-check-targets.json").string());
  CHECK(s->check().pass);
  CHECK_FALSE(s->measure_point().in_ref.check_failed);

  const omni::check::CheckLog log =
      omni::check::read_check_log((dir / "fake-check-log.jsonl").string());
  REQUIRE(log.checks.size() == 3);
  CHECK(log.checks[0].pass);
  CHECK_FALSE(log.checks[1].pass);
  CHECK(log.checks[2].pass);
  CHECK(log.checks[1].session == (dir / "session.json").string());
  CHECK(log.damaged.empty());
}

TEST_CASE("checks on the fake: scheduled every N points, refusals", "[checks]") {
  const fs::path dir = fresh_dir("schedule");
  {
    auto s = omni::open_session(fake_session(dir));
    s->record_check_targets((dir / "fake-check-targets.json").string(), 4);
  }
  auto s = omni::open_session(
      fake_session(dir, [](nlohmann::json& j) { j["checks"]["every_points"] = 3; }));
  CHECK(s->config().checks->schedule_text() == "scheduled checks: every 3 points");
  const fs::path log = dir / "fake-check-log.jsonl";
  for (int i = 0; i < 3; ++i) (void)s->measure_at({0.1, -0.05, 2.0});
  CHECK(log_lines(log) == 0);
  CHECK(s->check_due());
  (void)s->measure_at({0.1, -0.05, 2.0});  // the due check runs first
  CHECK(log_lines(log) == 1);
  CHECK_FALSE(s->check_due());

  SECTION("references recorded with another calibration are refused") {
    omni::check::CheckTargets t =
        omni::check::load_check_targets((dir / "fake-check-targets.json").string());
    t.calibration_sha256 = std::string(64, '0');
    omni::check::save_check_targets(t, (dir / "fake-check-targets.json").string());
    CHECK_THROWS_AS(s->check(), omni::CalibrationError);
  }
  SECTION("a target that cannot be seen fails the check with the reason") {
    omni::check::CheckTargets t =
        omni::check::load_check_targets((dir / "fake-check-targets.json").string());
    t.targets[1].p_in_ref_m = {0.6, -1.5, 1.9};  // aimed 38° up: nothing there
    omni::check::save_check_targets(t, (dir / "fake-check-targets.json").string());
    const CheckResult r = s->check();
    CHECK_FALSE(r.pass);
    CHECK_FALSE(r.targets[1].measured);
    CHECK_THAT(r.targets[1].message, Catch::Contains("not in view"));
  }
  SECTION("a session without checks") {
    auto plain = omni::open_session(source_path("tests/plugin/data/fake-session.json"));
    CHECK_THROWS_AS(plain->check(), omni::NotAvailableError);
    CHECK_FALSE(plain->check_due());
  }
}

TEST_CASE("checks on the simulated rig: a drift the rendered check sees", "[checks][sim]") {
  const fs::path dir = fresh_dir("sim");
  // The reference rig whose camera moves 20 µm/°C on the head, 20 → 30 °C over 30 minutes:
  // 0.2 mm at 30 min, against a check noise of ≈ 0.03 mm at 2 m (docs/checks.md).
  omni::sim::Rig rig = omni::sim::load_rig(source_path("share/rigs/paper-2024.json"));
  omni::sim::DriftModel drift;
  drift.reference_degc = 20;
  drift.temperature_s_degc = {{0, 20}, {1800, 30}};
  drift.camera_translation_m_per_degc = {20e-6, 0, 0};
  rig.drift = drift;
  rig.target_file = source_path("share/targets/paper-7x7.json");
  omni::sim::save_rig(rig, (dir / "rig.json").string());
  const Eigen::Vector3d static3 =
      rig.static_target("static3").ref_from_target * rig.target.reference_point_in_target;
  nlohmann::json j = {
      {"format", "omnimeter.session"},
      {"version", 1},
      {"instrument", "rig"},
      {"camera", "sim"},
      {"stage", "sim:"},
      {"rig", (dir / "rig.json").string()},
      {"calibration", source_path("share/sessions/paper-2024-truth-calibration.json")},
      {"target", source_path("share/targets/paper-7x7.json")},
      {"sim_target", "static0"},
      {"checks",
       {{"targets", "targets.json"},
        {"tolerance_mm", 0.1},
        {"frames_per_target", 2},
        {"log", "log.jsonl"},
        {"nominal_mm", {{"static3", {static3.x() * 1e3, static3.y() * 1e3, static3.z() * 1e3}}}}}}};
  omni::io::write_file_atomic((dir / "session.json").string(), j.dump(1));
  auto s = omni::open_session((dir / "session.json").string());
  omni::rig_set_drift_time(s->instrument(), 0.0);
  s->record_check_targets((dir / "targets.json").string(), 6);
  const CheckResult at0 = s->check();
  INFO(omni::check::summary_line(at0));
  CHECK(at0.pass);
  CHECK(at0.targets[0].abs_d_m < 0.1e-3);
  omni::rig_set_drift_time(s->instrument(), 1800.0);
  const CheckResult at30 = s->check();
  INFO(omni::check::summary_line(at30));
  CHECK_FALSE(at30.pass);
  CHECK(at30.targets[0].abs_d_m == Approx(0.2e-3).margin(0.06e-3));
  // The measured target (static0, at the aim point from before the check) is now flagged.
  const omni::FramedPoint p = s->measure_point();
  CHECK(p.in_ref.check_failed);
  auto fake = omni::open_session(source_path("tests/plugin/data/fake-session.json"));
  CHECK_THROWS_AS(omni::rig_set_drift_time(fake->instrument(), 0.0), omni::InvalidArgument);
}
