// PTU ASCII protocol: every command encoded byte for byte, replies decoded, errors mapped.
#include <catch2/catch.hpp>
#include <cmath>

#include "core/common/error.hpp"
#include "drivers/protocol/ptu_protocol.hpp"

using namespace omni::drivers;
using ptu::Op;

TEST_CASE("every PTU command encodes to its token, argument and delimiter", "[ptu][protocol]") {
  const std::vector<std::pair<Op, std::string>> table{
      {Op::kPP, "PP"}, {Op::kTP, "TP"}, {Op::kPO, "PO"}, {Op::kTO, "TO"}, {Op::kPS, "PS"},
      {Op::kTS, "TS"}, {Op::kPA, "PA"}, {Op::kTA, "TA"}, {Op::kPU, "PU"}, {Op::kTU, "TU"},
      {Op::kPL, "PL"}, {Op::kTL, "TL"}, {Op::kPD, "PD"}, {Op::kTD, "TD"}, {Op::kPN, "PN"},
      {Op::kPX, "PX"}, {Op::kTN, "TN"}, {Op::kTX, "TX"}, {Op::kPR, "PR"}, {Op::kTR, "TR"},
      {Op::kCI, "CI"}, {Op::kCV, "CV"}, {Op::kC, "C"},   {Op::kI, "I"},   {Op::kS, "S"},
      {Op::kA, "A"},   {Op::kH, "H"},   {Op::kHP, "HP"}, {Op::kHT, "HT"}, {Op::kR, "R"},
      {Op::kLE, "LE"}, {Op::kLD, "LD"}, {Op::kL, "L"},   {Op::kFT, "FT"}, {Op::kFV, "FV"},
      {Op::kED, "ED"}, {Op::kEE, "EE"}, {Op::kE, "E"},   {Op::kV, "V"}};
  for (const auto& [op, text] : table) {
    CHECK(ptu::encode(op) == text + " ");
    CHECK(ptu::encode(op, std::nullopt, '\r') == text + "\r");
    CHECK(ptu::encode(op, std::nullopt, '\n') == text + "\n");
    CHECK(ptu::encode(op, 1000) == text + "1000 ");
    CHECK(ptu::encode(op, -2500) == text + "-2500 ");
    REQUIRE(ptu::op_from_text(text));
    CHECK(*ptu::op_from_text(text) == op);
  }
  CHECK(*ptu::op_from_text("pp") == Op::kPP);  // case-insensitive
  CHECK(*ptu::op_from_text("Ed") == Op::kED);
  CHECK_FALSE(ptu::op_from_text("XY"));
  CHECK_THROWS_AS(ptu::encode(Op::kPP, 1, ';'), omni::InvalidArgument);
  // Exact bytes of a typical exchange.
  CHECK(ptu::encode(Op::kPP, 1000) == std::string{'P', 'P', '1', '0', '0', '0', ' '});
}

TEST_CASE("PTU replies decode in terse and verbose form, with echo and limit reports",
          "[ptu][protocol]") {
  auto r = ptu::decode_line("*\r\n");
  REQUIRE(r);
  CHECK(r->ok);
  CHECK(r->text.empty());
  CHECK_FALSE(r->number());

  r = ptu::decode_line("* -2500\r\n");
  REQUIRE(r);
  CHECK(*r->number() == -2500);

  r = ptu::decode_line("* Current Pan position is -2500\r\n");
  REQUIRE(r);
  CHECK(r->text == "Current Pan position is -2500");
  CHECK(*r->number() == -2500);

  r = ptu::decode_line("* 23.142857 seconds arc per position\r\n");
  REQUIRE(r);
  CHECK(*r->number() == Approx(23.142857).epsilon(1e-12));

  r = ptu::decode_line("* Minimum Pan position is -27999");
  CHECK(*r->number() == -27999);

  // With echo on the command and its delimiter come first.
  r = ptu::decode_line("PP1000 *\r\n");
  REQUIRE(r);
  CHECK(r->ok);
  r = ptu::decode_line("PP * 1000\r\n");
  CHECK(*r->number() == 1000);

  // An echo alone (CR-terminated command: echo, then LF, then the reply on its own line).
  CHECK_FALSE(ptu::decode_line("TP100\r\n"));

  r = ptu::decode_line("! Maximum allowable Pan position is 27999\r\n");
  REQUIRE(r);
  CHECK_FALSE(r->ok);
  CHECK(r->text == "Maximum allowable Pan position is 27999");

  // Unasked limit reports in front of a reply; a reset's "!T!T!P!P*".
  r = ptu::decode_line("!P* 1000\r\n");
  REQUIRE(r);
  CHECK(r->pan_limit_report);
  CHECK_FALSE(r->tilt_limit_report);
  CHECK(*r->number() == 1000);
  r = ptu::decode_line("!T!T!P!P*\r\n");
  REQUIRE(r);
  CHECK(r->ok);
  CHECK(r->pan_limit_report);
  CHECK(r->tilt_limit_report);

  CHECK_THROWS_AS(ptu::decode_line("*1000\r\n"), omni::ProtocolError);
  CHECK_THROWS_AS(ptu::decode_line("!\r\n"), omni::ProtocolError);
}

TEST_CASE("PTU refusals map to typed errors in one place", "[ptu][protocol]") {
  ptu::Reply ok{true, "1000", false, false};
  CHECK_NOTHROW(ptu::check(ok, "PP"));
  ptu::Reply range{false, "Maximum allowable Pan position is 27999", false, false};
  try {
    ptu::check(range, "PP99999");
    FAIL("no throw");
  } catch (const omni::DeviceError& e) {
    CHECK(std::string(e.what()).find("Maximum allowable Pan position is 27999") !=
          std::string::npos);
    CHECK(std::string(e.what()).find("PP99999") != std::string::npos);
  }
  ptu::Reply illegal{false, "Illegal Command", false, false};
  CHECK_THROWS_AS(ptu::check(illegal, "XX"), omni::ProtocolError);
}

TEST_CASE("PTU steps and radians round-trip", "[ptu][protocol]") {
  const double res = 23.142857;  // arc-seconds per position
  const double step_rad = res / 3600.0 * M_PI / 180.0;
  CHECK(ptu::radians_from_steps(28000, res) == Approx(M_PI).epsilon(1e-8));  // 648000″ = 180°
  for (long s : {-27999L, -1L, 0L, 1L, 12345L, 27999L}) {
    CHECK(ptu::steps_from_radians(ptu::radians_from_steps(double(s), res), res) == s);
  }
  // Any angle is within half a step of the angle of its nearest step.
  for (double rad = -3.0; rad < 3.0; rad += 0.0137) {
    const long s = ptu::steps_from_radians(rad, res);
    CHECK(std::abs(ptu::radians_from_steps(double(s), res) - rad) <= 0.5 * step_rad + 1e-15);
  }
  CHECK_THROWS_AS(ptu::steps_from_radians(NAN, res), omni::InvalidArgument);
  CHECK_THROWS_AS(ptu::steps_from_radians(1.0, 0.0), omni::InvalidArgument);
}
