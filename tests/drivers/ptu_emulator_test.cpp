// The PTU emulator in process (no I/O): the device behaviours of issue 5, byte for byte.
#include <catch2/catch.hpp>

#include "drivers/emulators/ptu_emulator.hpp"

using namespace omni::drivers;
using namespace std::chrono_literals;

namespace {

struct Rig {
  std::shared_ptr<ManualClock> clock = std::make_shared<ManualClock>();
  PtuEmulator ptu;
  Rig() : ptu(PtuEmulatorOptions{}, quiet(), clock) {}
  static SimStageOptions quiet() {
    SimStageOptions o;
    o.pan.noise_sigma_rad = o.tilt.noise_sigma_rad = 0;
    return o;
  }
  /// Advances the clock until the emulator has something to say (at most `limit`).
  std::string wait_output(SteadyClock::duration limit = 30s) {
    const TimePoint end = clock->now() + limit;
    std::string out;
    while (out.empty() && clock->now() < end) {
      clock->advance(5ms);
      out = ptu.poll();
    }
    return out;
  }
};

}  // namespace

TEST_CASE("PTU echo is on at power-up and ED/EE/E switch and report it", "[ptu][emulator]") {
  Rig r;
  CHECK(r.ptu.feed("PP ") == "PP * 0\r\n");
  CHECK(r.ptu.feed("pp1000 ") == "pp1000 *\r\n");  // case-insensitive, echo keeps the case
  CHECK(r.ptu.feed("E ") == "E * Echoing ON\r\n");
  CHECK(r.ptu.feed("ED ") == "ED *\r\n");  // echoed: echo was on when it came in
  CHECK(r.ptu.feed("E ") == "* Echoing OFF\r\n");
  CHECK(r.ptu.feed("EE ") == "*\r\n");  // not echoed: echo was off when it came in
  CHECK(r.ptu.feed("E ") == "E * Echoing ON\r\n");
}

TEST_CASE("PTU delimiters: space, CR, LF; CR/LF-ended commands get a line feed first",
          "[ptu][emulator]") {
  Rig r;
  CHECK(r.ptu.feed("TP100\r") == "TP100\r\n*\r\n");
  r.clock->advance(5s);
  CHECK(r.ptu.feed("TP100\n") == "TP100\n\n*\r\n");
  CHECK(r.ptu.feed("ED\r\n") == "ED\r\n*\r\n");  // the LF after CR is an empty command
  CHECK(r.ptu.feed("TP\r") == "\n* 100\r\n");
  // A command split across reads is answered once complete; several in one read in one write.
  CHECK(r.ptu.feed("T").empty());
  CHECK(r.ptu.feed("P ") == "* 100\r\n");
  CHECK(r.ptu.feed("PN PX ") == "* -27999\r\n* 27999\r\n");
  CHECK(r.ptu.feed("XYZ ") == "! Illegal Command\r\n");
  CHECK(r.ptu.feed("PP12x ") == "! Illegal Command Argument\r\n");
  CHECK(r.ptu.feed("PN5 ") == "! Illegal Command Argument\r\n");
}

TEST_CASE("PTU terse and verbose feedback use the manual's phrases", "[ptu][emulator]") {
  Rig r;
  r.ptu.feed("ED ");
  CHECK(r.ptu.feed("PR ") == "* 23.142857\r\n");
  CHECK(r.ptu.feed("FV ") == "*\r\n");
  CHECK(r.ptu.feed("PR ") == "* 23.142857 seconds arc per position\r\n");
  CHECK(r.ptu.feed("TR ") == "* 23.142857 seconds arc per position\r\n");
  CHECK(r.ptu.feed("PN ") == "* Minimum Pan position is -27999\r\n");
  CHECK(r.ptu.feed("PX ") == "* Maximum Pan position is 27999\r\n");
  CHECK(r.ptu.feed("TN ") == "* Minimum Tilt position is -7000\r\n");
  CHECK(r.ptu.feed("TX ") == "* Maximum Tilt position is 7000\r\n");
  CHECK(r.ptu.feed("PS ") == "* Target Pan speed is 3000 positions/sec\r\n");
  CHECK(r.ptu.feed("TA ") == "* Tilt acceleration is 12000 positions/sec^2\r\n");
  CHECK(r.ptu.feed("PU ") == "* Pan upper speed limit is 6000 positions/sec\r\n");
  CHECK(r.ptu.feed("PP-2500 ") == "*\r\n");
  r.wait_output(5s);
  CHECK(r.ptu.feed("PP ") == "* Current Pan position is -2500\r\n");
  CHECK(r.ptu.feed("FT ") == "*\r\n");
  CHECK(r.ptu.feed("PP ") == "* -2500\r\n");
  CHECK(r.ptu.feed("V ").find("* ") == 0);
}

TEST_CASE("PTU out-of-range requests are refused in the manual's words, never clamped",
          "[ptu][emulator][limits]") {
  Rig r;
  r.ptu.feed("ED ");
  CHECK(r.ptu.feed("PP27999 ") == "*\r\n");
  CHECK(r.ptu.feed("PP28000 ") == "! Maximum allowable Pan position is 27999\r\n");
  CHECK(r.ptu.feed("PP-28000 ") == "! Minimum allowable Pan position is -27999\r\n");
  CHECK(r.ptu.feed("TP7001 ") == "! Maximum allowable Tilt position is 7000\r\n");
  CHECK(r.ptu.feed("PS6001 ") == "! Maximum allowable Pan speed is 6000\r\n");
  CHECK(r.ptu.feed("PA99999 ") == "! Maximum allowable Pan acceleration is 40000\r\n");
  // The refused request left the target where the accepted one put it.
  CHECK(r.ptu.stage().target(Axis::kPan) == Approx(27999 * 23.142857 / 3600 * M_PI / 180));
}

TEST_CASE("PTU A echoes at once and answers * when the motion ends (slaved mode)",
          "[ptu][emulator]") {
  Rig r;
  CHECK(r.ptu.feed("S ") == "S *\r\n");
  CHECK(r.ptu.feed("PP3000 ") == "PP3000 *\r\n");
  CHECK_FALSE(r.ptu.stage().moving(Axis::kPan));  // slaved: waits for A
  const TimePoint t0 = r.clock->now();
  CHECK(r.ptu.feed("A PP ") == "A ");  // echo only; "PP " waits behind the A like on the device
  CHECK(r.ptu.stage().moving(Axis::kPan));
  const std::string done = r.wait_output();
  // 3000 steps at 3000 steps/s with 12000 steps/s²: 1 s + 0.25 s.
  CHECK(std::chrono::duration<double>(r.clock->now() - t0).count() == Approx(1.25).margin(0.01));
  CHECK(done == "*\r\nPP * 3000\r\n");
}

TEST_CASE("PTU reset answers !T!T!P!P* when done; limit hits are reported", "[ptu][emulator]") {
  Rig r;
  r.ptu.feed("ED PP2000 ");
  r.wait_output(5s);
  CHECK(r.ptu.feed("R ") == "");
  CHECK(r.wait_output() == "!T!T!P!P*\r\n");
  CHECK(r.ptu.feed("PP ") == "* 0\r\n");
  // With limits disabled a request beyond them drives into the hard stop: "!P" unasked.
  CHECK(r.ptu.feed("LD PP40000 ") == "*\r\n*\r\n");
  CHECK(r.wait_output(60s) == "!P");
  CHECK(r.ptu.feed("L ") == "* LD\r\n");
}

TEST_CASE("PTU velocity mode takes signed speeds", "[ptu][emulator]") {
  Rig r;
  r.ptu.feed("ED CV ");
  CHECK(r.ptu.feed("C ") == "* CV\r\n");
  CHECK(r.ptu.feed("PS-1000 ") == "*\r\n");
  r.clock->advance(1s);
  CHECK(r.ptu.feed("PD ") == "* -1000\r\n");
  CHECK(r.ptu.feed("PS0 CI ") == "*\r\n*\r\n");
}

TEST_CASE("PTU TCP banner names the PAN-TILT controller and Initializing", "[ptu][emulator]") {
  Rig r;
  const std::string banner = r.ptu.on_connect();
  CHECK(banner.find("PAN-TILT") != std::string::npos);
  CHECK(banner.find("Initializing...") != std::string::npos);
}
