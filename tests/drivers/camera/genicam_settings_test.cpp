// genicam: URIs: the device by id, serial or address, every setting, and errors that name the part
// that is wrong; the readings at a frame's exposure from readings around the grab.
#include <catch2/catch.hpp>

#include "core/common/error.hpp"
#include "drivers/camera/exposure_readings.hpp"
#include "drivers/camera/genicam_settings.hpp"
#include "tests/support/thrown.hpp"

using namespace omni::drivers;
using namespace std::chrono_literals;

namespace {
std::string error_of(const std::string& uri) {
  return omni::test::error_message<omni::InvalidArgument>([&] { parse_genicam_uri(uri); });
}
}  // namespace

TEST_CASE("genicam URIs name the device one way", "[camera][uri]") {
  const GenicamSettings a = parse_genicam_uri("genicam://Aravis-Fake-OMNI1");
  CHECK(a.device_id == "Aravis-Fake-OMNI1");
  CHECK(a.serial.empty());
  CHECK(a.timestamp == StampMarks::kExposureStart);
  CHECK_FALSE(a.timestamp_given);
  CHECK(a.clock == CameraClock::kDevice);
  const GenicamSettings b = parse_genicam_uri("genicam://?address=127.0.0.1");
  CHECK(b.address == "127.0.0.1");
  CHECK(b.device_id.empty());
  CHECK(parse_genicam_uri("genicam://?serial=21990412").serial == "21990412");
  CHECK(error_of("genicam://").find("name the device once") != std::string::npos);
  CHECK(error_of("genicam://X?serial=1").find("name the device once") != std::string::npos);
  CHECK(error_of("v4l2:/dev/video0").find("scheme") != std::string::npos);
  CHECK(error_of("genicam:X").find("'//'") != std::string::npos);
}

TEST_CASE("every genicam setting parses", "[camera][uri]") {
  const GenicamSettings s = parse_genicam_uri(
      "genicam://cam?pixel_format=Mono12Packed&width=2592&height=1944&offset_x=8&offset_y=4"
      "&exposure_us=1500&gain=3.5&frame_rate_hz=30&trigger=line2&packet_size=8192&buffers=12"
      "&timestamp=exposure_end&clock=ptp&timeout_ms=2500");
  CHECK(s.pixel_format == MonoFormat::kMono12Packed);
  CHECK(*s.width == 2592);
  CHECK(*s.height == 1944);
  CHECK(*s.offset_x == 8);
  CHECK(*s.offset_y == 4);
  CHECK(*s.exposure_us == 1500);
  CHECK(*s.gain == 3.5);
  CHECK(*s.frame_rate_hz == 30);
  CHECK(s.trigger == TriggerMode::kLine);
  CHECK(s.trigger_line == 2);
  CHECK(*s.packet_size == 8192);
  CHECK(*s.buffers == 12);
  CHECK(s.timestamp == StampMarks::kExposureEnd);
  CHECK(s.timestamp_given);
  CHECK(s.clock == CameraClock::kPtp);
  CHECK(s.silence_timeout_s == Approx(2.5));
  CHECK(parse_genicam_uri("genicam://c?packet_size=auto").packet_size_auto);
  CHECK(parse_genicam_uri("genicam://c?trigger=software").trigger == TriggerMode::kSoftware);
}

TEST_CASE("bad genicam settings name the key", "[camera][uri]") {
  CHECK(error_of("genicam://c?exposure=10").find("unknown parameter 'exposure'") !=
        std::string::npos);
  CHECK(error_of("genicam://c?exposure=10").find("exposure_us") != std::string::npos);
  CHECK(error_of("genicam://c?pixel_format=RGB8").find("Mono8") != std::string::npos);
  CHECK(error_of("genicam://c?exposure_us=abc").find("exposure_us='abc'") != std::string::npos);
  CHECK(error_of("genicam://c?exposure_us=-5").find("exposure_us must be > 0") !=
        std::string::npos);
  CHECK(error_of("genicam://c?trigger=line").find("trigger") != std::string::npos);
  CHECK(error_of("genicam://c?trigger=hardware").find("free_run, software or lineN") !=
        std::string::npos);
  CHECK(error_of("genicam://c?packet_size=100").find("576..65500") != std::string::npos);
  CHECK(error_of("genicam://c?clock=gps").find("device, host or ptp") != std::string::npos);
  CHECK(error_of("genicam://c?width=10&width=20").find("twice") != std::string::npos);
  CHECK(error_of("genicam://c?width").find("key=value") != std::string::npos);
}

TEST_CASE("the readings at a frame's exposure lie between the readings around the grab",
          "[camera][exposure]") {
  const TimePoint t0 = SteadyClock::now();
  const AngleReading before{0.10, -0.20, t0};
  const AngleReading after{0.14, -0.16, t0 + 40ms};
  const auto mid = reading_at_exposure(before, after, t0 + 10ms);
  REQUIRE(mid);
  CHECK(mid->pan_rad == Approx(0.11));
  CHECK(mid->tilt_rad == Approx(-0.19));
  CHECK(mid->stamp == t0 + 10ms);
  CHECK_FALSE(reading_at_exposure(before, after, t0 - 1ms));  // exposed before: grab another
  CHECK(reading_at_exposure(before, after, t0 + 45ms)->pan_rad == Approx(0.14));
  CHECK_THROWS_AS(reading_at_exposure(before, after, t0 + 80ms), omni::DeviceError);
}
