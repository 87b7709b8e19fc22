// The emulated rig over real protocols, in process: the GenICam source receives the rig rendered
// at the PTU's true pose (the target's pose measured on the received pixels agrees with the
// truth), the exposure time and the pixel format the client sets are honoured, motion during a
// long exposure blurs the image, frames are stamped at their exposure, and the rig's camera file
// for the session is the rig file's main camera.
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <vector>

#include "core/common/error.hpp"
#include "core/sim/rig.hpp"
#include "core/vision/dot_detector.hpp"
#include "core/vision/visp_camera.hpp"
#include "drivers/camera/genicam_camera_source.hpp"
#include "drivers/emulators/rig_emulator.hpp"
#include "drivers/sim/sim_stage.hpp"
#include "tests/drivers/camera/fake_gv_camera.hpp"

using namespace omni;
using namespace omni::drivers;
using namespace std::chrono_literals;
using Seconds = std::chrono::duration<double>;

namespace {

// The reference rig's file (OMNI_SHARE_DIR, else the source tree's share/).
const std::string kRigFile = sim::default_share_dir() + "/rigs/paper-2024.json";

RigEmulatorOptions options(const std::string& serial) {
  RigEmulatorOptions o;
  o.rig_file = kRigFile;
  o.camera.serial = serial;
  return o;
}

std::string camera_uri(const std::string& extra) {
  return "genicam://?address=127.0.0.1&width=2592&height=1944&trigger=free_run&packet_size=8192"
         "&timestamp=exposure_start&clock=host&timeout_ms=3000" +
         extra;
}

// The sharpness of the dots' edges across the motion: the 98th percentile of |horizontal
// gradient| around the target's centre (the noise's gradients are far smaller than an edge's).
double edge_energy(const vpImage<unsigned char>& img, const vision::TargetObservation& obs) {
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& p : obs.centres_px) c += p;
  c /= static_cast<double>(obs.centres_px.size());
  std::vector<int> g;
  for (int v = static_cast<int>(c.y()) - 120; v < static_cast<int>(c.y()) + 120; ++v) {
    for (int u = static_cast<int>(c.x()) - 120; u < static_cast<int>(c.x()) + 120; ++u) {
      g.push_back(std::abs(static_cast<int>(img[v][u + 1]) - static_cast<int>(img[v][u])));
    }
  }
  std::nth_element(g.begin(), g.begin() + g.size() * 98 / 100, g.end());
  return g[g.size() * 98 / 100];
}

}  // namespace

TEST_CASE("the session's camera file for the emulated rig is the rig's main camera",
          "[rig_emulator]") {
  const sim::Rig rig = sim::load_rig(kRigFile);
  const camera::Camera file =
      vision::load_camera_xml(sim::default_share_dir() + "/cameras/paper-2024-main-rig.xml");
  CHECK(file.width == rig.main.width_px);
  CHECK(file.height == rig.main.height_px);
  CHECK(file.intrinsics.px == rig.main.intrinsics.px);
  CHECK(file.intrinsics.py == rig.main.intrinsics.py);
  CHECK(file.intrinsics.u0 == rig.main.intrinsics.u0);
  CHECK(file.intrinsics.v0 == rig.main.intrinsics.v0);
  CHECK(file.intrinsics.kud == rig.main.intrinsics.kud);
  CHECK(file.intrinsics.kdu == rig.main.intrinsics.kdu);
}

TEST_CASE("the emulated camera shows the rig at the stage's true pose, stamped at its exposure",
          "[rig_emulator]") {
  RigEmulator emulator(options("OMNIRIG1"));
  CHECK(emulator.camera_id() == "Aravis-Fake-OMNIRIG1");
  const sim::Rig rig = sim::load_rig(kRigFile);
  GenicamCameraSource camera(
      parse_genicam_uri(camera_uri("&pixel_format=Mono8&exposure_us=500&frame_rate_hz=10")),
      deadline_in(30s));
  CHECK(camera.state().exposure_us == Approx(500));
  const Rigid3d truth = rig.stage
                            .ref_from_cam(rig.stage.encoder1.true_from_reading(0),
                                          rig.stage.encoder2.true_from_reading(0))
                            .inverse() *
                        rig.static_target(rig.link_target).ref_from_target;
  for (int k = 0; k < 3; ++k) {
    const TimePoint asked = SteadyClock::now();
    const auto f = camera.grab(deadline_in(20s));
    REQUIRE(f);
    REQUIRE(f->image.getWidth() == 2592);
    CHECK(f->exposure_s == Approx(0.0005));
    CHECK(f->timing->arrival > f->stamp);  // exposed, then sent
    CHECK(f->stamp > asked - 10s);         // not a stale frame
    const vision::TargetObservation obs =
        vision::detect_dot_target(f->image, rig.main.intrinsics, rig.target);
    CHECK(obs.dots_used == rig.target.num_dots());
    // The pose measured on the received pixels is the truth the emulator rendered.
    CHECK((obs.cam_from_target.translation() - truth.translation()).norm() < 0.5e-3);
  }
  CHECK(emulator.stats().frames >= 3);
  CHECK(emulator.stats().fill_errors == 0);
}

TEST_CASE("a long exposure of a turning stage is blurred; Mono16 carries the same image",
          "[rig_emulator]") {
  RigEmulator emulator(options("OMNIRIG2"));
  const sim::Rig rig = sim::load_rig(kRigFile);
  const auto edges = [&](double exposure_us, const std::string& format) {
    GenicamCameraSource camera(
        parse_genicam_uri(camera_uri("&pixel_format=" + format + "&frame_rate_hz=10&exposure_us=" +
                                     std::to_string(exposure_us))),
        deadline_in(30s));
    auto f = camera.grab(deadline_in(20s));
    REQUIRE(f);
    CHECK(camera.state().pixel_format == format);
    const vision::TargetObservation obs =
        vision::detect_dot_target(f->image, rig.main.intrinsics, rig.target);
    return edge_energy(f->image, obs);
  };
  const double still = edges(200, "Mono8");
  CHECK(edges(200, "Mono16") == Approx(still).epsilon(0.15));  // another frame, the same scene
  // Turning at 2 °/s the target moves ≈ 0.25 px per ms in the image: a 20 ms exposure smears it
  // by ≈ 5 px, a 0.2 ms one by 0.05 px.
  emulator.stage().set_velocity(2.0 * M_PI / 180, 0.0, deadline_in(10s));
  std::this_thread::sleep_for(300ms);
  const double moving_short = edges(200, "Mono8");
  const double moving_long = edges(20000, "Mono8");
  emulator.stage().set_velocity(0.0, 0.0, deadline_in(10s));
  INFO("edge energy: still " << still << ", moving 0.2 ms " << moving_short << ", moving 20 ms "
                             << moving_long);
  CHECK(moving_short == Approx(still).epsilon(0.15));
  CHECK(moving_long < 0.75 * moving_short);
  CHECK(emulator.stats().renders > emulator.stats().frames);  // the blur took several renders
}

int main(int argc, char** argv) { return omni::test::gige_test_main(argc, argv, false); }
