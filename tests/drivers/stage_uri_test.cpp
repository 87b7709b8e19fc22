// Stage URIs: parsing (errors name the bad part) and open_stage against the emulators.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>

#include "core/common/error.hpp"
#include "drivers/devices/stage_uri.hpp"
#include "drivers/sim/sim_stage.hpp"
#include "tests/drivers/device_fixture.hpp"
#include "tests/support/thrown.hpp"

using namespace omni::drivers;
using namespace omni::drivers::testing;
using namespace std::chrono_literals;

namespace {
std::string error_of(const std::string& uri) {
  return omni::test::error_message<omni::InvalidArgument>([&] { StageUri::parse(uri); });
}
}  // namespace

TEST_CASE("stage URIs parse", "[uri]") {
  StageUri u = StageUri::parse("ptu:///dev/ttyUSB0?baud=9600");
  CHECK(u.scheme == "ptu");
  CHECK(u.path == "/dev/ttyUSB0");
  CHECK(u.integer("baud", 0) == 9600);
  u = StageUri::parse("ptu+tcp://192.168.1.110:4000");
  CHECK(u.host == "192.168.1.110");
  CHECK(u.port == 4000);
  u = StageUri::parse("pelco:///dev/ttyS0?addr=1&baud=2400");
  CHECK(u.path == "/dev/ttyS0");
  CHECK(u.integer("addr", 0) == 1);
  CHECK(u.integer("baud", 0) == 2400);
  u = StageUri::parse("sim:?rig=share/rigs/paper-2024.json");
  CHECK(u.text("rig", "") == "share/rigs/paper-2024.json");
  CHECK(StageUri::parse("sim:").params.empty());
}

TEST_CASE("stage URI errors name the bad part", "[uri]") {
  CHECK(error_of("foo://x").find("unknown scheme 'foo'") != std::string::npos);
  CHECK(error_of("ptu+tcp://host:99999").find("port '99999'") != std::string::npos);
  CHECK(error_of("ptu+tcp://host").find("HOST:PORT") != std::string::npos);
  CHECK(error_of("ptu:///dev/ttyUSB0?speed=9600").find("unknown parameter 'speed'") !=
        std::string::npos);
  CHECK(error_of("ptu://dev/ttyUSB0").find("empty host") != std::string::npos);
  CHECK(error_of("pelco:/dev/ttyS0").find("'//'") != std::string::npos);
  CHECK(error_of("nothing").find("no scheme") != std::string::npos);
  CHECK(error_of("sim:foo").find("no path") != std::string::npos);
  CHECK_THROWS_AS(StageUri::parse("ptu:///dev/x?baud=fast").integer("baud", 0),
                  omni::InvalidArgument);
  CHECK_THROWS_AS(open_stage("pelco:///dev/null?tilt=sideways"), omni::InvalidArgument);
}

TEST_CASE("sim:?rig=FILE simulates the rig file's stage", "[uri][sim]") {
  const char* share = std::getenv("OMNI_SHARE_DIR");
  REQUIRE(share != nullptr);
  auto stage = open_stage(std::string("sim:?rig=") + share + "/rigs/paper-2024.json");
  auto* sim = dynamic_cast<SimStage*>(stage.get());
  REQUIRE(sim != nullptr);
  const SimStageOptions& o = sim->options();
  REQUIRE(o.model);
  // docs/simulation.md: scale error 5e-5 and 0.001° repeatability on each encoder.
  CHECK(std::abs(o.pan.encoder.scale - 1) > 1e-6);
  CHECK(o.pan.noise_sigma_rad == Approx(0.001 * M_PI / 180));
  // The stage pose comes from the rig's kinematics at the true angles.
  const omni::Rigid3d pose = sim->ref_from_cam_true();
  CHECK(pose.matrix().isApprox(o.model->ref_from_cam(0, 0).matrix(), 1e-12));
  CHECK_THROWS_AS(open_stage("sim:?rig=/nonexistent/rig.json"), omni::FormatError);
}

TEST_CASE("open_stage opens every kind of stage", "[uri][device]") {
  auto sim = open_stage("sim:?seed=3");
  CHECK(dynamic_cast<SimStage*>(sim.get()) != nullptr);

  auto ptu_pty = serve(std::make_unique<PtuEmulator>(), Link::kPty);
  auto ptu = open_stage("ptu://" + ptu_pty->endpoint() + "?baud=9600", deadline_in(2s));
  CHECK(ptu->describe().find(ptu_pty->endpoint()) != std::string::npos);
  CHECK_NOTHROW(ptu->angles(deadline_in(1s)));

  auto ptu_tcp = serve(std::make_unique<PtuEmulator>(), Link::kTcp);
  auto ptu2 = open_stage("ptu+tcp://127.0.0.1:" + std::to_string(ptu_tcp->port()), deadline_in(2s));
  CHECK_NOTHROW(ptu2->angles(deadline_in(1s)));

  auto pelco_pty = serve(std::make_unique<PelcoEmulator>(), Link::kPty);
  auto pelco =
      open_stage("pelco://" + pelco_pty->endpoint() + "?addr=1&baud=2400", deadline_in(2s));
  CHECK_NOTHROW(pelco->angles(deadline_in(1s)));

  CHECK_THROWS_AS(open_stage("ptu:///nonexistent/ttyX"), omni::DeviceError);
}
