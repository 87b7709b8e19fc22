// The session API: configuration parsing (errors name file and field), path resolution, the
// output frame, and the fake instrument's geometry.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "core/calibration/calibration_file.hpp"
#include "core/io/atomic_file.hpp"
#include "plugin/session/fake_instrument.hpp"
#include "plugin/session/rig_instrument.hpp"
#include "plugin/session/session.hpp"
#include "tests/support/test_files.hpp"
#include "tests/support/thrown.hpp"

namespace {

std::string data_dir() { return omni::test::source_path("tests/plugin/data"); }

// Writes a config into a fresh temporary folder and returns its path.
std::string write_config(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() / "omni_session_test";
  std::filesystem::create_directories(dir);
  const auto path = dir / name;
  std::ofstream(path) << text;
  return path.string();
}

std::string error_of(const std::string& path) {
  return omni::test::error_message<omni::FormatError>([&] { omni::load_session_config(path); });
}

// The shipped simulated paper-2024 session with its paths made absolute, to be edited and
// written elsewhere.
nlohmann::json reference_session_json() {
  const char* share = std::getenv("OMNI_SHARE_DIR");
  REQUIRE(share != nullptr);
  const std::string dir = std::string(share) + "/sessions/";
  nlohmann::json j = nlohmann::json::parse(omni::io::read_file(dir + "sim-paper-2024.json"));
  for (const char* key : {"rig", "calibration", "target"}) {
    j[key] = (std::filesystem::path(dir) / j[key].get<std::string>()).lexically_normal().string();
  }
  return j;
}

}  // namespace

TEST_CASE("session config: a fake session resolves paths against its folder") {
  const omni::SessionConfig c = omni::load_session_config(data_dir() + "/fake-session.json");
  CHECK(c.instrument == "fake");
  CHECK(c.calibration_file == data_dir() + "/fake-calibration.json");
  CHECK(c.frame_name == "ref");
  CHECK(c.fake.target_in_ref_m.isApprox(Eigen::Vector3d(0.1, -0.05, 2.0)));
  CHECK(c.fake.sigma_m == Approx(30e-6));
  CHECK(c.fake.limits.tilt.max_rad == Approx(60.0 * M_PI / 180.0));
}

TEST_CASE("session config: errors name the file and the field") {
  const std::string head = R"({"format": "omnimeter.session", "version": 1, )";
  CHECK_THAT(error_of(write_config("a.json", head + R"("calibration": "c.json"})")),
             Catch::Contains("a.json") && Catch::Contains("instrument"));
  CHECK_THAT(error_of(write_config("b.json", head + R"("instrument": "fake"})")),
             Catch::Contains("calibration"));
  CHECK_THAT(error_of(write_config("c.json", head + R"("instrument": "rig", "calibration": "x"})")),
             Catch::Contains("camera"));
  CHECK_THAT(error_of(write_config("d.json", R"({"format": "omnimeter.rig", "version": 1})")),
             Catch::Contains("format"));
  CHECK_THAT(error_of(write_config("e.json", head + R"("instrument": "fake", "calibration": "x",
      "output_frame": {"name": "part", "rotation": [[1,0,0],[0,1,0],[0,0,2]],
                       "translation_mm": [0,0,0]}})")),
             Catch::Contains("output_frame.rotation"));
  CHECK_THAT(error_of(write_config("f.json", head + R"("instrument": "fake", "calibration": "x",
      "output_frame": {"name": "part"}})")),
             Catch::Contains("output_frame"));
  CHECK_THAT(error_of(write_config("g.json", head + R"("instrument": "fake", "calibration": "x",
      "fake": {"pan_limits_deg": [10, -10]}})")),
             Catch::Contains("fake.pan_limits_deg"));
  CHECK_THAT(error_of(write_config("h.json", head + R"("instrument": "fake", "calibration": "x",
      "output_frame": {"name": "has space"}})")),
             Catch::Contains("output_frame.name"));
}

TEST_CASE("open_session: calibration problems are CalibrationErrors naming the file") {
  CHECK_THROWS_MATCHES(
      omni::open_session(data_dir() + "/fake-missing-calibration.json"), omni::CalibrationError,
      Catch::Matchers::Predicate<omni::CalibrationError>([](const auto& e) {
        return std::string(e.what()).find("no-such-calibration.json") != std::string::npos;
      }));
  CHECK_THROWS_AS(omni::open_session(data_dir() + "/fake-garbage-calibration.json"),
                  omni::CalibrationError);
}

TEST_CASE("fake instrument: aiming puts the optical axis through the point") {
  omni::FakeInstrumentConfig cfg;
  omni::FakeInstrument fake(cfg);
  const Eigen::Vector3d p(0.7, -0.3, 1.5);
  fake.aim(p);
  const omni::InstrumentStatus st = fake.status();
  const Eigen::Vector3d d = omni::FakeInstrument::axis_direction(st.pan_rad, st.tilt_rad);
  CHECK(d.cross(p.normalized()).norm() < 1e-12);
  CHECK(d.dot(p) > 0);
  CHECK(fake.aim_point().isApprox(p));
  fake.home();
  CHECK(fake.aim_point().isApprox(Eigen::Vector3d(0, 0, cfg.home_distance_m)));
  CHECK_THROWS_AS(fake.aim(Eigen::Vector3d(0, 1, 0)), omni::OutOfReachError);
  CHECK_THROWS_AS(fake.aim(Eigen::Vector3d(0, -2, 0.01)), omni::OutOfReachError);
  CHECK_THROWS_AS(fake.aim(Eigen::Vector3d(0, 0, 0.2)), omni::OutOfReachError);   // too near
  CHECK_THROWS_AS(fake.aim(Eigen::Vector3d(0, 0, 10.5)), omni::OutOfReachError);  // too far
}

TEST_CASE("session: a user frame maps points, covariances and aims") {
  auto s = omni::open_session(data_dir() + "/fake-part-frame.json");
  REQUIRE(s->frame_name() == "part");
  auto& fake = dynamic_cast<omni::FakeInstrument&>(s->instrument());
  const Eigen::Vector3d truth_part = s->config().frame_from_ref * fake.truth_in_ref();
  CHECK(truth_part.isApprox(Eigen::Vector3d(0.06, 0.12, 2.03)));
  const omni::FramedPoint p = s->measure_point();
  CHECK(p.frame_name == "part");
  const Eigen::Vector3d e = p.p_in_frame - truth_part;
  CHECK(e.dot(p.covariance_in_frame_m2.inverse() * e) < 16.27);  // chi2(3), 99.9 %
  // The record in R is kept alongside, with the covariance rotated into the frame.
  CHECK((s->config().frame_from_ref * p.in_ref.p_in_ref).isApprox(p.p_in_frame));
  const Eigen::Matrix3d r = s->config().frame_from_ref.linear();
  CHECK((r * p.in_ref.covariance_m2 * r.transpose()).isApprox(p.covariance_in_frame_m2));
  s->aim(truth_part);
  CHECK(s->aim_point().isApprox(truth_part));
  CHECK(fake.aim_point().isApprox(fake.truth_in_ref()));
}

TEST_CASE("session: the fake target leaves the view when the stage turns away") {
  auto s = omni::open_session(data_dir() + "/fake-session.json");
  CHECK_NOTHROW(s->measure_point());
  s->aim(Eigen::Vector3d(2.0, 0.0, 0.0));
  CHECK_THROWS_AS(s->measure_point(), omni::NotVisibleError);
  CHECK_THROWS_AS(s->aim(Eigen::Vector3d(NAN, 0, 1)), omni::InvalidArgument);
}

TEST_CASE("rig session: the simulated paper-2024 rig measures its target within its covariance") {
  const char* share = std::getenv("OMNI_SHARE_DIR");
  REQUIRE(share != nullptr);
  auto s = omni::open_session(std::string(share) + "/sessions/sim-paper-2024.json");
  const Eigen::Vector3d truth = omni::rig_truth_in_ref(s->instrument());
  // The target is in view at the start angles: rendered, detected and measured on pixels.
  double sum_d2 = 0;
  const int n = 6;
  for (int i = 0; i < n; ++i) {
    const omni::FramedPoint p = s->measure_point();
    REQUIRE(p.in_ref.ok());
    CHECK(p.in_ref.dots_used == 49);
    const Eigen::Vector3d e = p.p_in_frame - truth;
    const double d2 = e.dot(p.covariance_in_frame_m2.inverse() * e);
    INFO("error " << e.transpose() * 1e3 << " mm, sigma " << p.in_ref.sigma_m().transpose() * 1e3
                  << " mm, d2 " << d2);
    CHECK(d2 < 16.27);  // χ²(3), 99.9 %
    sum_d2 += d2;
  }
  // Mean of n χ²(3) draws: 3 ± sqrt(6/n); 5 standard errors.
  CHECK(sum_d2 / n < 3.0 + 5.0 * std::sqrt(6.0 / n));
  // Aim at the truth and measure there; turn away and the target is out of view.
  s->aim(truth);
  const omni::FramedPoint at = s->measure_at(truth);
  const Eigen::Vector3d e = at.p_in_frame - truth;
  CHECK(e.dot(at.covariance_in_frame_m2.inverse() * e) < 16.27);
  s->aim(Eigen::Vector3d(2.0, 0.0, 0.0));
  CHECK_THROWS_AS(s->measure_point(), omni::NotVisibleError);
  // The rig's stage turns without limits: straight down is within reach.
  CHECK_NOTHROW(s->aim(Eigen::Vector3d(0.0, 1.0, 0.0)));
}

TEST_CASE("rig session: the session's stage limits bound aiming") {
  nlohmann::json j = reference_session_json();
  j["stage_limits_deg"] = {{"tilt", {-60.0, 60.0}}};
  const std::string path =
      (std::filesystem::temp_directory_path() / "omnimeter-limited-session.json").string();
  omni::io::write_file_atomic(path, j.dump());
  auto s = omni::open_session(path);
  std::remove(path.c_str());
  CHECK_THROWS_AS(s->aim(Eigen::Vector3d(0.0, 1.0, 0.0)), omni::OutOfReachError);
  CHECK_NOTHROW(s->aim(Eigen::Vector3d(0.5, 0.3, 2.0)));

  j["stage_limits_deg"] = {{"tilt", {-400.0, 60.0}}};
  omni::io::write_file_atomic(path, j.dump());
  try {
    omni::open_session(path);
    FAIL("opened");
  } catch (const omni::FormatError& e) {
    CHECK_THAT(e.what(), Catch::Contains("stage_limits_deg") && Catch::Contains("hardware"));
  }
  std::remove(path.c_str());
}

TEST_CASE("rig session: a point whose sigma is above the session's limit is refused with both") {
  nlohmann::json j = reference_session_json();
  const std::string path =
      (std::filesystem::temp_directory_path() / "omnimeter-sigma-limit-session.json").string();
  // Far above the point's σ: measured.
  j["max_point_sigma_mm"] = 10.0;
  omni::io::write_file_atomic(path, j.dump());
  CHECK(omni::open_session(path)->measure_point().in_ref.ok());
  // Far below it: refused, naming its σ and the limit.
  j["max_point_sigma_mm"] = 1e-6;
  omni::io::write_file_atomic(path, j.dump());
  auto s = omni::open_session(path);
  try {
    s->measure_point();
    FAIL("measured");
  } catch (const omni::Error& e) {
    CHECK_THAT(e.what(), Catch::Contains("uncertainty above the limit") &&
                             Catch::Contains("0.000 mm (max sigma)"));
  }
  j["max_point_sigma_mm"] = -1.0;
  omni::io::write_file_atomic(path, j.dump());
  try {
    omni::open_session(path);
    FAIL("opened");
  } catch (const omni::FormatError& e) {
    CHECK_THAT(e.what(), Catch::Contains("max_point_sigma_mm"));
  }
  std::remove(path.c_str());
}

TEST_CASE("rig session: a rig without its parts answers what is missing") {
  const char* src = std::getenv("OMNI_SOURCE_DIR");
  REQUIRE(src != nullptr);
  try {
    omni::open_session(std::string(src) + "/tests/plugin/data/rig-session.json");
    FAIL("opened");
  } catch (const omni::FormatError& e) {
    CHECK_THAT(e.what(), Catch::Contains("rig"));
  }
}

TEST_CASE("rig session: a point outside the calibration's range of readings is flagged") {
  const char* share = std::getenv("OMNI_SHARE_DIR");
  REQUIRE(share != nullptr);
  const std::string dir = std::string(share) + "/sessions/";
  const std::filesystem::path tmp = std::filesystem::temp_directory_path();
  // The session's calibration, claimed to come from pan readings within ±10° only.
  omni::Calibration cal = omni::read_calibration(dir + "paper-2024-calibration.json");
  cal.valid_range.known = true;
  cal.valid_range.pan_min_rad = -10.0 * M_PI / 180;
  cal.valid_range.pan_max_rad = 10.0 * M_PI / 180;
  cal.valid_range.tilt_min_rad = -10.0 * M_PI / 180;
  cal.valid_range.tilt_max_rad = 10.0 * M_PI / 180;
  const std::string cal_path = (tmp / "omnimeter-narrow-calibration.json").string();
  omni::write_calibration(cal_path, cal);
  nlohmann::json j = nlohmann::json::parse(omni::io::read_file(dir + "sim-paper-2024.json"));
  for (const char* key : {"rig", "target"}) {
    j[key] = (std::filesystem::path(dir) / j[key].get<std::string>()).lexically_normal().string();
  }
  j["calibration"] = cal_path;
  j["sim_target"] = "static6";  // 44° of pan from the station
  const std::string path = (tmp / "omnimeter-narrow-session.json").string();
  omni::io::write_file_atomic(path, j.dump());
  auto s = omni::open_session(path);
  const Eigen::Vector3d truth = omni::rig_truth_in_ref(s->instrument());
  const omni::FramedPoint far = s->measure_at(truth);
  CHECK(far.in_ref.ok());
  CHECK(far.in_ref.extrapolated);
  CHECK_THAT(far.in_ref.message, Catch::Contains("extrapolated") && Catch::Contains("pan"));
  // Within the range, the same instrument does not flag (static0, 3° of pan).
  j["sim_target"] = "static0";
  omni::io::write_file_atomic(path, j.dump());
  auto s0 = omni::open_session(path);
  const omni::FramedPoint near = s0->measure_at(omni::rig_truth_in_ref(s0->instrument()));
  CHECK(near.in_ref.ok());
  CHECK_FALSE(near.in_ref.extrapolated);
  CHECK(near.in_ref.message.empty());
  std::remove(path.c_str());
  std::remove(cal_path.c_str());
}
