// The Pelco-D emulator in process: frames in, frames out.
#include <catch2/catch.hpp>

#include "core/common/error.hpp"
#include "drivers/emulators/fault_spec.hpp"
#include "drivers/emulators/pelco_emulator.hpp"
#include "tests/drivers/stage_options.hpp"

using namespace omni::drivers;
using namespace std::chrono_literals;

using testing::stage_options;

TEST_CASE("Pelco-D emulator moves, answers queries and keeps presets", "[pelco][emulator]") {
  auto clock = std::make_shared<ManualClock>();
  PelcoEmulator head(PelcoEmulatorOptions{}, stage_options(false), clock);
  using namespace pelco;
  CHECK(head.feed(encode(set_pan(1, 9000)) + encode(set_tilt(1, 35000))).empty());
  clock->advance(20s);
  CHECK(head.feed(encode(query_pan(1))) == encode(position_reply(1, op::kPanReply, 9000)));
  CHECK(head.feed(encode(query_tilt(1))) == encode(position_reply(1, op::kTiltReply, 35000)));
  head.feed(encode(set_preset(1, 3)));
  head.feed(encode(set_pan(1, 0)));
  clock->advance(20s);
  CHECK(head.feed(encode(query_pan(1))) == encode(position_reply(1, op::kPanReply, 0)));
  head.feed(encode(goto_preset(1, 3)));
  clock->advance(20s);
  CHECK(head.feed(encode(query_pan(1))) == encode(position_reply(1, op::kPanReply, 9000)));
  head.feed(encode(clear_preset(1, 3)) + encode(set_pan(1, 100)));
  clock->advance(20s);
  head.feed(encode(goto_preset(1, 3)));  // cleared: ignored
  clock->advance(20s);
  CHECK(head.feed(encode(query_pan(1))) == encode(position_reply(1, op::kPanReply, 100)));
}

TEST_CASE("Pelco-D emulator drops bad frames, ignores other addresses, resynchronises",
          "[pelco][emulator]") {
  auto clock = std::make_shared<ManualClock>();
  PelcoEmulator head(PelcoEmulatorOptions{}, stage_options(false), clock);
  using namespace pelco;
  std::string bad = encode(query_pan(1));
  bad[6] = static_cast<char>(bad[6] + 1);
  CHECK(head.feed(bad).empty());
  CHECK(head.bad_frames() >= 1);
  CHECK(head.feed(encode(query_pan(2))).empty());
  // Garbage before a good frame, and a frame split over two reads.
  const std::string q = encode(query_pan(1));
  CHECK(head.feed(std::string("\x12\x34", 2) + q.substr(0, 3)).empty());
  CHECK(head.feed(q.substr(3)) == encode(position_reply(1, op::kPanReply, 0)));
}

TEST_CASE("Pelco-D emulator speed commands drive velocity mode with direction bits",
          "[pelco][emulator]") {
  auto clock = std::make_shared<ManualClock>();
  PelcoEmulatorOptions options;
  PelcoEmulator head(options, stage_options(false), clock);
  using namespace pelco;
  head.feed(encode(move(1, -1, kMaxSpeed, +1, 0x20)));
  clock->advance(1s);
  CHECK(head.stage().velocity(Axis::kPan) == Approx(-options.max_speed_rad_s));
  CHECK(head.stage().velocity(Axis::kTilt) == Approx(options.max_speed_rad_s * 0x20 / 0x3F));
  head.feed(encode(stop(1)));
  clock->advance(2s);
  CHECK_FALSE(head.stage().moving(Axis::kPan));
  CHECK_FALSE(head.stage().moving(Axis::kTilt));
}

TEST_CASE("Pelco-D emulator tilt encoding is configurable", "[pelco][emulator]") {
  auto clock = std::make_shared<ManualClock>();
  PelcoEmulatorOptions options;
  options.tilt_encoding = pelco::TiltEncoding::kSigned;
  PelcoEmulator head(options, stage_options(false), clock);
  using namespace pelco;
  head.feed(encode(set_tilt(1, static_cast<std::uint16_t>(-1500))));  // −15.00° as int16
  clock->advance(10s);
  CHECK(head.stage().exact_readings().tilt_rad == Approx(-15 * M_PI / 180));
  CHECK(head.feed(encode(query_tilt(1))) ==
        encode(position_reply(1, op::kTiltReply, static_cast<std::uint16_t>(-1500))));
}

TEST_CASE("fault specs parse, and bad items are named", "[faults]") {
  const FaultSpec f = FaultSpec::parse(
      "drop=0.25,corrupt=0.5,delay=40,disconnect=3,outage=200,stuck=tilt,limit=pan@150,seed=9");
  CHECK(f.drop_probability == 0.25);
  CHECK(f.corrupt_probability == 0.5);
  CHECK(f.delay == 40ms);
  CHECK(f.disconnect_after == 3);
  CHECK(f.outage == 200ms);
  CHECK(*f.stuck == Axis::kTilt);
  CHECK(*f.limit_axis == Axis::kPan);
  CHECK(f.limit_after == 150ms);
  CHECK(f.seed == 9);
  CHECK(f.any());
  CHECK_FALSE(FaultSpec::parse("").any());
  for (const char* bad :
       {"drop=2", "delay=-1", "stuck=roll", "bogus=1", "drop", "delay=abc", "disconnect=0"}) {
    try {
      FaultSpec::parse(bad);
      FAIL(bad);
    } catch (const omni::InvalidArgument& e) {
      CHECK(std::string(e.what()).find(std::string(bad).substr(0, 4)) != std::string::npos);
    }
  }
}

TEST_CASE("Pelco-D emulator: zero pan (0x49 and go to preset 0x22), 180° flip, preset range",
          "[pelco][emulator]") {
  auto clock = std::make_shared<ManualClock>();
  PelcoEmulator head(PelcoEmulatorOptions{}, stage_options(false), clock);
  using namespace pelco;
  head.feed(encode(set_pan(1, 9000)));  // 90°
  clock->advance(20s);
  CHECK(head.feed(encode(set_zero_position(1))).empty());  // no reply, as for every command
  CHECK(head.feed(encode(query_pan(1))) == encode(position_reply(1, op::kPanReply, 0)));
  head.feed(encode(set_pan(1, 1000)));  // 10° from the new zero: 100° on the stage
  clock->advance(20s);
  CHECK(head.feed(encode(query_pan(1))) == encode(position_reply(1, op::kPanReply, 1000)));
  CHECK(head.stage().exact_readings().pan_rad == Approx(100 * M_PI / 180));
  head.feed(encode(goto_preset(1, kZeroPanPreset)));
  CHECK(head.feed(encode(query_pan(1))) == encode(position_reply(1, op::kPanReply, 0)));
  head.feed(encode(goto_preset(1, kFlipPreset)));
  clock->advance(20s);
  CHECK(head.feed(encode(query_pan(1))) == encode(position_reply(1, op::kPanReply, 18000)));
  // Presets 0x01..0x20 are stored; 0x30 is not a preset, so going to it does nothing.
  head.feed(encode(set_preset(1, 0x30)));
  head.feed(encode(set_pan(1, 500)));
  clock->advance(20s);
  head.feed(encode(goto_preset(1, 0x30)));
  clock->advance(20s);
  CHECK(head.feed(encode(query_pan(1))) == encode(position_reply(1, op::kPanReply, 500)));
  // Commands of heads with lenses or auxiliaries: accepted, ignored, never answered.
  for (std::uint8_t opcode :
       {op::kSetAux, op::kClearAux, op::kPatternStart, op::kPatternStop, op::kRunPattern,
        op::kZoomSpeed, op::kFocusSpeed, op::kSetZoom, op::kQueryZoom}) {
    Frame f;
    f.address = 1;
    f.cmd2 = opcode;
    f.data2 = 1;
    CHECK(head.feed(encode(f)).empty());
  }
  CHECK(head.feed(encode(query_pan(1))) == encode(position_reply(1, op::kPanReply, 500)));
}
