// Pelco-D protocol: frames byte for byte, checksum, decode errors, angle encodings.
#include <catch2/catch.hpp>
#include <cmath>

#include "core/common/error.hpp"
#include "drivers/protocol/pelco_protocol.hpp"

using namespace omni::drivers;

namespace {
std::string bytes(std::initializer_list<int> b) {
  std::string s;
  for (int v : b) s.push_back(static_cast<char>(v));
  return s;
}
}  // namespace

TEST_CASE("Pelco-D commands encode byte for byte", "[pelco][protocol]") {
  using namespace pelco;
  // Sum of bytes 2..6 mod 256 in the last byte.
  CHECK(encode(stop(1)) == bytes({0xFF, 0x01, 0x00, 0x00, 0x00, 0x00, 0x01}));
  CHECK(encode(move(1, +1, 0x20, 0, 0)) == bytes({0xFF, 0x01, 0x00, 0x02, 0x20, 0x00, 0x23}));
  CHECK(encode(move(1, -1, 0x3F, 0, 0)) == bytes({0xFF, 0x01, 0x00, 0x04, 0x3F, 0x00, 0x44}));
  CHECK(encode(move(1, 0, 0, +1, 0x10)) == bytes({0xFF, 0x01, 0x00, 0x08, 0x00, 0x10, 0x19}));
  CHECK(encode(move(1, 0, 0, -1, 0x10)) == bytes({0xFF, 0x01, 0x00, 0x10, 0x00, 0x10, 0x21}));
  CHECK(encode(move(2, +1, 0xFF, -1, 0x3F)) == bytes({0xFF, 0x02, 0x00, 0x12, 0xFF, 0x3F, 0x52}));
  CHECK(encode(set_preset(1, 5)) == bytes({0xFF, 0x01, 0x00, 0x03, 0x00, 0x05, 0x09}));
  CHECK(encode(clear_preset(1, 5)) == bytes({0xFF, 0x01, 0x00, 0x05, 0x00, 0x05, 0x0B}));
  CHECK(encode(goto_preset(1, 5)) == bytes({0xFF, 0x01, 0x00, 0x07, 0x00, 0x05, 0x0D}));
  CHECK(encode(remote_reset(1)) == bytes({0xFF, 0x01, 0x00, 0x0F, 0x00, 0x00, 0x10}));
  // 90.00° = 9000 = 0x2328; 0x01+0x4B+0x23+0x28 = 0x97.
  CHECK(encode(set_pan(1, 9000)) == bytes({0xFF, 0x01, 0x00, 0x4B, 0x23, 0x28, 0x97}));
  CHECK(encode(set_tilt(1, 35999)) == bytes({0xFF, 0x01, 0x00, 0x4D, 0x8C, 0x9F, 0x79}));
  CHECK(encode(query_pan(1)) == bytes({0xFF, 0x01, 0x00, 0x51, 0x00, 0x00, 0x52}));
  CHECK(encode(query_tilt(1)) == bytes({0xFF, 0x01, 0x00, 0x53, 0x00, 0x00, 0x54}));
  CHECK(encode(position_reply(1, op::kPanReply, 9000)) ==
        bytes({0xFF, 0x01, 0x00, 0x59, 0x23, 0x28, 0xA5}));
  CHECK(encode(position_reply(1, op::kTiltReply, 100)) ==
        bytes({0xFF, 0x01, 0x00, 0x5B, 0x00, 0x64, 0xC0}));
  // The checksum wraps mod 256.
  CHECK(checksum(Frame{0xFF, 0xFF, 0xFF, 0xFF, 0xFF}) == 0xFB);

  CHECK_THROWS_AS(move(1, 1, 0x40, 0, 0), omni::InvalidArgument);
  CHECK_THROWS_AS(move(1, 0, 0, 1, 0xFF), omni::InvalidArgument);  // turbo is pan only
  CHECK_THROWS_AS(set_pan(1, 36000), omni::InvalidArgument);
}

TEST_CASE("Pelco-D frames decode and bad ones are protocol errors", "[pelco][protocol]") {
  using namespace pelco;
  for (const Frame& f : {stop(1), move(3, 1, 5, -1, 7), set_pan(1, 12345), query_tilt(9),
                         position_reply(1, op::kTiltReply, 35000)}) {
    CHECK(decode(encode(f)) == f);
  }
  std::string good = encode(set_pan(1, 9000));
  std::string wrong_sum = good;
  wrong_sum[6] = static_cast<char>(wrong_sum[6] ^ 0x01);
  CHECK_THROWS_AS(decode(wrong_sum), omni::ProtocolError);
  std::string wrong_sync = good;
  wrong_sync[0] = 0x7F;
  CHECK_THROWS_AS(decode(wrong_sync), omni::ProtocolError);
  CHECK_THROWS_AS(decode(good.substr(0, 6)), omni::ProtocolError);
  // Any single flipped bit in bytes 2..6 changes the sum.
  for (int i = 1; i < 6; ++i) {
    for (int bit = 0; bit < 8; ++bit) {
      std::string b = good;
      b[i] = static_cast<char>(b[i] ^ (1 << bit));
      CHECK_THROWS_AS(decode(b), omni::ProtocolError);
    }
  }
}

TEST_CASE("Pelco-D angle conversions round-trip for every tilt encoding", "[pelco][protocol]") {
  using namespace pelco;
  const double cdeg = M_PI / 18000;  // one wire unit [rad]
  CHECK(pan_to_wire(0) == 0);
  CHECK(pan_to_wire(M_PI / 2) == 9000);
  CHECK(pan_to_wire(-M_PI / 2) == 27000);
  CHECK(pan_from_wire(27000) == Approx(-M_PI / 2));
  for (double a = -3.1; a < 3.1; a += 0.0731) {
    CHECK(std::abs(pan_from_wire(pan_to_wire(a)) - a) <= 0.5 * cdeg + 1e-12);
  }
  CHECK(tilt_to_wire(-0.01 * M_PI / 180, TiltEncoding::kWrapped) == 35999);
  CHECK(tilt_to_wire(-0.01 * M_PI / 180, TiltEncoding::kSigned) == 0xFFFF);
  CHECK(tilt_to_wire(+0.01 * M_PI / 180, TiltEncoding::kInverted) == 35999);
  CHECK(tilt_to_wire(M_PI / 4, TiltEncoding::kWrapped) == 4500);
  for (auto e : {TiltEncoding::kWrapped, TiltEncoding::kInverted, TiltEncoding::kSigned}) {
    for (double t = -1.5; t < 1.5; t += 0.0377) {
      CHECK(std::abs(tilt_from_wire(tilt_to_wire(t, e), e) - t) <= 0.5 * cdeg + 1e-12);
    }
  }
  CHECK(tilt_encoding_from_text("signed") == TiltEncoding::kSigned);
  CHECK_THROWS_AS(tilt_encoding_from_text("sideways"), omni::InvalidArgument);
}
