// Tracking through the session API in real time, on the simulated rig: the rendered camera, the
// dot-target vision, the tracking loop and the stage (in-process SimStage, or the PTU emulator over
// TCP through the real driver), every point judged against the simulation's truth at its
// exposure time with its own covariance.
#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>
#include <vector>

#include "core/io/atomic_file.hpp"
#include "drivers/emulators/start_emulator.hpp"
#include "drivers/sim/rig_stage_options.hpp"
#include "plugin/session/rig_instrument.hpp"
#include "plugin/session/session.hpp"
#include "tests/support/test_files.hpp"

namespace {

using omni::test::share_dir;

// The reference session with absolute paths and `edit` applied, written to a temporary file.
std::string session_file(const std::string& name, const nlohmann::json& edit) {
  const std::string dir = share_dir() + "/sessions/";
  nlohmann::json j = nlohmann::json::parse(omni::io::read_file(dir + "sim-paper-2024.json"));
  for (const char* key : {"rig", "calibration", "target"}) {
    j[key] = (std::filesystem::path(dir) / j[key].get<std::string>()).lexically_normal().string();
  }
  j.merge_patch(edit);
  const std::string path =
      (std::filesystem::temp_directory_path() / ("omnimeter-" + name + ".json")).string();
  omni::io::write_file_atomic(path, j.dump(2));
  return path;
}

struct Collected {
  std::mutex mutex;
  std::vector<omni::FramedPoint> points;
  std::vector<Eigen::Vector3d> truths;
};

// Tracks for `seconds`, keeping each point with the truth at its exposure time.
void track_for(omni::Session& s, double seconds, Collected& out) {
  s.track_start([&](const omni::FramedPoint& p) {
    const Eigen::Vector3d truth = omni::rig_truth_at(s.instrument(), p.in_ref.time_s);
    std::lock_guard<std::mutex> lock(out.mutex);
    out.points.push_back(p);
    out.truths.push_back(truth);
  });
  std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
  s.track_stop();
}

struct Scores {
  int n = 0;
  double mean_err_mm = 0, max_err_mm = 0, mean_d2 = 0;
  int inside95 = 0;
};

Scores score(const Collected& c, std::size_t skip) {
  Scores s;
  for (std::size_t i = skip; i < c.points.size(); ++i) {
    const Eigen::Vector3d e = c.points[i].p_in_frame - c.truths[i];
    const double d2 = e.dot(c.points[i].covariance_in_frame_m2.inverse() * e);
    s.mean_err_mm += e.norm() * 1e3;
    s.max_err_mm = std::max(s.max_err_mm, e.norm() * 1e3);
    s.mean_d2 += d2;
    s.inside95 += d2 < 7.815 ? 1 : 0;
    if (std::getenv("OMNI_DEBUG_TRACK")) {
      std::printf("%zu e_mm %8.4f %8.4f %8.4f sig_mm %7.4f %7.4f %7.4f d2 %6.2f t %.3f\n", i,
                  e.x() * 1e3, e.y() * 1e3, e.z() * 1e3, c.points[i].in_ref.sigma_m().x() * 1e3,
                  c.points[i].in_ref.sigma_m().y() * 1e3, c.points[i].in_ref.sigma_m().z() * 1e3,
                  d2, c.points[i].in_ref.time_s - c.points[0].in_ref.time_s);
    }
    ++s.n;
  }
  if (s.n > 0) {
    s.mean_err_mm /= s.n;
    s.mean_d2 /= s.n;
  }
  return s;
}

}  // namespace

TEST_CASE("tracking session: a static target is centred and measured within its covariance",
          "[tracking][session]") {
  auto s = omni::open_session(session_file("track-static", nlohmann::json::object()));
  const omni::InstrumentStatus before = s->status();
  Collected c;
  track_for(*s, 4.0, c);
  const omni::InstrumentStatus after = s->status();
  INFO("frames " << after.track.frames << ", points " << c.points.size() << ", state "
                 << after.track.state << ", error '" << after.track.error << "'");
  CHECK(after.track.error.empty());
  CHECK_FALSE(after.tracking);
  REQUIRE(c.points.size() >= 10);
  // The stage turned to centre the target (it starts 2-3 degrees off).
  CHECK(std::hypot(after.pan_rad - before.pan_rad, after.tilt_rad - before.tilt_rad) > 0.01);
  CHECK(after.track.state == "tracking");
  const Scores sc = score(c, 0);
  INFO("mean " << sc.mean_err_mm << " mm, max " << sc.max_err_mm << " mm, NEES " << sc.mean_d2
               << ", inside95 " << sc.inside95 << "/" << sc.n);
  CHECK(sc.max_err_mm < 0.5);
  CHECK(sc.mean_d2 < 3.0 + 5.0 * std::sqrt(6.0 / sc.n) + 3.0);  // honest to a factor ~2
  // Nothing arrives after track_stop, and measuring works again.
  const std::size_t n = c.points.size();
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  CHECK(c.points.size() == n);
  CHECK(s->measure_point().in_ref.ok());
}

TEST_CASE("tracking session: a target on the T2 rail at 100 mm/s is followed and measured",
          "[tracking][session]") {
  auto s = omni::open_session(session_file(
      "track-rail", {{"sim_trajectory", share_dir() + "/trajectories/t2-rail-100mms.json"}}));
  // As a user would: aim at where the target starts, then follow it (its time starts with
  // track_start, so it is still there).
  s->aim(omni::rig_truth_in_ref(s->instrument()));
  Collected c;
  track_for(*s, 5.0, c);
  const omni::InstrumentStatus st = s->status();
  INFO("frames " << st.track.frames << ", points " << c.points.size() << ", lost "
                 << st.track.lock_lost_frames << ", error '" << st.track.error << "'");
  CHECK(st.track.error.empty());
  REQUIRE(c.points.size() >= 20);
  CHECK(st.track.lock_lost_frames == 0);
  // The target moved about 0.5 m: the points follow it.
  CHECK((c.truths.back() - c.truths.front()).norm() > 0.3);
  const Scores sc = score(c, 0);
  INFO("mean " << sc.mean_err_mm << " mm, max " << sc.max_err_mm << " mm, NEES " << sc.mean_d2
               << ", inside95 " << sc.inside95 << "/" << sc.n);
  CHECK(sc.mean_err_mm < 0.3);
  CHECK(sc.inside95 >= 0.8 * sc.n);
}

TEST_CASE("tracking session: the PTU emulator over TCP is the stage", "[tracking][session][ptu]") {
  // The emulator plays the rig's stage (its true kinematics and encoders); the simulated camera
  // renders at the true angles its readings stand for.
  omni::drivers::EmulatorConfig cfg;
  cfg.kind = "ptu";
  cfg.pty = false;
  cfg.tcp = "127.0.0.1:0";
  cfg.stage = omni::drivers::sim_options_from_rig(share_dir() + "/rigs/paper-2024.json");
  auto server = omni::drivers::start_emulator(cfg);
  auto s =
      omni::open_session(session_file("track-ptu", {{"stage", "ptu+tcp://" + server->endpoint()}}));
  CHECK_THAT(s->status().description, Catch::Contains("PTU"));
  Collected c;
  track_for(*s, 4.0, c);
  const omni::InstrumentStatus st = s->status();
  INFO("frames " << st.track.frames << ", points " << c.points.size() << ", state "
                 << st.track.state << ", error '" << st.track.error << "'");
  CHECK(st.track.error.empty());
  REQUIRE(c.points.size() >= 10);
  CHECK(st.track.state == "tracking");
  const Scores sc = score(c, 0);
  INFO("mean " << sc.mean_err_mm << " mm, max " << sc.max_err_mm << " mm");
  // The PTU's readings are quantised (the emulator's resolution); the camera sees exactly the
  // angles the readings stand for, so the points stay near the static truth.
  CHECK(sc.max_err_mm < 1.0);
}
