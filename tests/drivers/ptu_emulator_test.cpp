// The PTU emulator in process (no I/O), byte for byte: every reply of the conformance table in
// docs/drivers.md in terse and verbose feedback, for each model; echo on and off; the three
// delimiters; several commands on one line; power-up options; motion replies.
#include <catch2/catch.hpp>

#include <vector>

#include "drivers/emulators/ptu_emulator.hpp"
#include "tests/drivers/stage_options.hpp"

using namespace omni::drivers;
using namespace std::chrono_literals;

namespace {

struct Rig {
  std::shared_ptr<ManualClock> clock = std::make_shared<ManualClock>();
  PtuEmulator ptu;
  explicit Rig(PtuEmulatorOptions o = {}) : ptu(o, testing::stage_options(false), clock) {}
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

PtuEmulatorOptions options(PtuModel model, bool verbose, bool echo) {
  PtuEmulatorOptions o;
  o.model = model;
  o.verbose = verbose;
  o.echo = echo;
  return o;
}

struct Expect {
  std::string command, terse, verbose;
};

/// The reply of every query at power-up, in the manual's words (docs/drivers.md conformance).
std::vector<Expect> power_up_queries(const PtuModelSpec& s) {
  const auto n = [](long v) { return std::to_string(v); };
  char pr[32], tr[32];
  std::snprintf(pr, sizeof pr, "%.6f", s.pan_arcsec_per_step);
  std::snprintf(tr, sizeof tr, "%.6f", s.tilt_arcsec_per_step);
  std::vector<Expect> e{
      {"PP", "* 0", "* Current Pan position is 0"},
      {"TP", "* 0", "* Current Tilt position is 0"},
      {"PO", "* 0", s.e_series ? "* Target Pan position is 0" : "* Current Pan position is 0"},
      {"TO", "* 0", s.e_series ? "* Target Tilt position is 0" : "* Current Tilt position is 0"},
      {"PR", std::string("* ") + pr,
       std::string("* ") + pr +
           (s.e_series ? " seconds arc per position" : " seconds arc per Pan position")},
      {"TR", std::string("* ") + tr,
       std::string("* ") + tr +
           (s.e_series ? " seconds arc per position" : " seconds arc per Tilt position")},
      {"PN", "* " + n(s.pan_min), "* Minimum Pan position is " + n(s.pan_min)},
      {"PX", "* " + n(s.pan_max), "* Maximum Pan position is " + n(s.pan_max)},
      {"TN", "* " + n(s.tilt_min), "* Minimum Tilt position is " + n(s.tilt_min)},
      {"TX", "* " + n(s.tilt_max), "* Maximum Tilt position is " + n(s.tilt_max)},
      {"PS", "* " + n(s.speed), "* Target Pan speed is " + n(s.speed) + " positions/sec"},
      {"TS", "* " + n(s.speed), "* Target Tilt speed is " + n(s.speed) + " positions/sec"},
      {"PD", "* 0", "* Current Pan speed is 0 positions/sec"},
      {"TD", "* 0", "* Current Tilt speed is 0 positions/sec"},
      {"PA", "* " + n(s.accel), "* Pan acceleration is " + n(s.accel) + " positions/sec^2"},
      {"TA", "* " + n(s.accel), "* Tilt acceleration is " + n(s.accel) + " positions/sec^2"},
      {"PB", "* " + n(s.base_speed),
       "* Current Pan base speed is " + n(s.base_speed) + " positions/sec"},
      {"TB", "* " + n(s.base_speed),
       "* Current Tilt base speed is " + n(s.base_speed) + " positions/sec"},
      {"PU", "* " + n(s.upper_speed),
       "* Maximum Pan speed is " + n(s.upper_speed) + " positions/sec"},
      {"TU", "* " + n(s.upper_speed),
       "* Maximum Tilt speed is " + n(s.upper_speed) + " positions/sec"},
      {"PL", "* " + n(s.lower_speed),
       "* Minimum Pan speed is " + n(s.lower_speed) + " positions/sec"},
      {"TL", "* " + n(s.lower_speed),
       "* Minimum Tilt speed is " + n(s.lower_speed) + " positions/sec"},
      {"L", "* LE", "* Limit bounds are ENABLED (soft limits enabled)"},
      {"C", "* CI", s.e_series ? "* PTU is in Independent Mode" : "* CI"},
      {"E", "* Echoing OFF", "* Echoing OFF"},
      {"V", "* " + s.version, "* " + s.version},
      {"PH", "* R", "* Pan in REGULAR hold power mode"},
      {"TH", "* R", "* Tilt in REGULAR hold power mode"},
      {"PM", "* R", "* Pan in REGULAR move power mode"},
      {"TM", "* R", "* Tilt in REGULAR move power mode"},
      {"WP", "* A", "* A"},
      {"WT", "* A", "* A"},
      {"XYZ", "! Illegal Command", "! Illegal Command"},
      {"PP12x", "! Illegal Command Argument", "! Illegal Command Argument"},
      {"PN5", "! Illegal Command Argument", "! Illegal Command Argument"},
      {"PHX", "! Illegal Command Argument", "! Illegal Command Argument"},
  };
  const std::string o = s.e_series ? "* 30.0,86,86,86" : "* Input 30 VDC @ 86 degF";
  e.push_back({"O", o, o});
  if (s.e_series) {
    e.push_back({"PNU", "* " + n(s.pan_min), "* " + n(s.pan_min)});
    e.push_back({"PXU", "* " + n(s.pan_max), "* " + n(s.pan_max)});
    e.push_back({"TNU", "* " + n(s.tilt_min), "* " + n(s.tilt_min)});
    e.push_back({"TXU", "* " + n(s.tilt_max), "* " + n(s.tilt_max)});
    e.push_back({"RPS", "* " + n(s.upper_speed), "* " + n(s.upper_speed)});
    e.push_back({"RTS", "* " + n(s.upper_speed), "* " + n(s.upper_speed)});
    e.push_back({"PC", "* D", "* D"});
    e.push_back({"CE", "* D", "* D"});
  } else {
    for (const char* c : {"PNU", "PXU", "TNU", "TXU", "LU", "RPS", "RTS", "PCE", "CEC"}) {
      e.push_back({c, "! Illegal Command", "! Illegal Command"});
    }
  }
  return e;
}

}  // namespace

TEST_CASE("PTU models: d46 is the default; names parse; bad names are refused", "[ptu][emulator]") {
  CHECK(PtuEmulatorOptions{}.model == PtuModel::kD46);
  CHECK(ptu_model_from_text("D48E") == PtuModel::kD48E);
  CHECK(ptu_model_from_text("e46") == PtuModel::kE46);
  CHECK_THROWS_AS(ptu_model_from_text("d47"), omni::InvalidArgument);
  for (PtuModel m : {PtuModel::kD46, PtuModel::kE46, PtuModel::kD48E}) {
    const PtuModelSpec s = ptu_model_spec(m);
    CHECK_NOTHROW(s.check());
    CHECK(s.banner.find("PAN-TILT") != std::string::npos);
    CHECK(s.banner.find("Initializing...") != std::string::npos);
    CHECK(s.version.find("Pan-Tilt Controller") == 0);
    CHECK(ptu_model_name(m) == s.name);
  }
}

TEST_CASE("PTU every query's reply, terse and verbose, for each model", "[ptu][emulator]") {
  const PtuModel model = GENERATE(PtuModel::kD46, PtuModel::kE46, PtuModel::kD48E);
  const bool verbose = GENERATE(false, true);
  INFO(ptu_model_name(model) << (verbose ? " verbose" : " terse"));
  Rig r(options(model, verbose, false));
  for (const Expect& e : power_up_queries(r.ptu.spec())) {
    INFO(e.command);
    CHECK(r.ptu.feed(e.command + " ") == (verbose ? e.verbose : e.terse) + "\r\n");
  }
  CHECK(r.ptu.feed("F ") == (verbose ? "* ASCII verbose mode\r\n" : "* ASCII terse mode\r\n"));
}

TEST_CASE("PTU settings: each set command, its refusals in the manual's words, its query",
          "[ptu][emulator]") {
  const PtuModel model = GENERATE(PtuModel::kD46, PtuModel::kE46, PtuModel::kD48E);
  INFO(ptu_model_name(model));
  Rig r(options(model, true, false));
  const PtuModelSpec& s = r.ptu.spec();
  const auto n = [](long v) { return std::to_string(v); };
  // Speed bounds (D46 manual 4.4.6): PU is settable; PS beyond it is refused.
  CHECK(r.ptu.feed("PS" + n(s.upper_speed + 1) + " ") ==
        "! Pan speed cannot exceed " + n(s.upper_speed) + " positions/sec\r\n");
  CHECK(r.ptu.feed("PU" + n(s.max_upper_speed + 1) + " ") ==
        "! Pan speed cannot exceed " + n(s.max_upper_speed) + " positions/sec\r\n");
  CHECK(r.ptu.feed("PU1500 ") == "*\r\n");
  CHECK(r.ptu.feed("PU ") == "* Maximum Pan speed is 1500 positions/sec\r\n");
  CHECK(r.ptu.feed("PS ") == "* Target Pan speed is 1500 positions/sec\r\n");  // kept in bounds
  CHECK(r.ptu.feed("PS1600 ") == "! Pan speed cannot exceed 1500 positions/sec\r\n");
  CHECK(r.ptu.feed("PL-1 ") == "! Motor speed cannot be less than 0 pos/sec\r\n");
  CHECK(r.ptu.feed("PL40 ") == "*\r\n");
  CHECK(r.ptu.feed("PL ") == "* Minimum Pan speed is 40 positions/sec\r\n");
  CHECK(r.ptu.feed("TU ") == "* Maximum Tilt speed is " + n(s.upper_speed) + " positions/sec\r\n");
  // Delta speed (4.4.3), base speed (4.4.5), acceleration (4.4.4).
  CHECK(r.ptu.feed("PS1000 PD-150 PS ") == "*\r\n*\r\n* Target Pan speed is 850 positions/sec\r\n");
  CHECK(r.ptu.feed("PB500 PB ") == "*\r\n* Current Pan base speed is 500 positions/sec\r\n");
  CHECK(r.ptu.feed("PA" + n(s.max_accel + 1) + " ") ==
        "! Maximum allowable Pan acceleration is " + n(s.max_accel) + "\r\n");
  CHECK(r.ptu.feed("TA1500 TA ") == "*\r\n* Tilt acceleration is 1500 positions/sec^2\r\n");
  // Positions beyond the factory limits (4.3.4), never clamped.
  CHECK(r.ptu.feed("PP" + n(s.pan_max + 1) + " ") ==
        "! Maximum allowable Pan position is " + n(s.pan_max) + "\r\n");
  CHECK(r.ptu.feed("TP" + n(s.tilt_min - 1) + " ") ==
        "! Minimum allowable Tilt position is " + n(s.tilt_min) + "\r\n");
  CHECK(r.ptu.stage().target(Axis::kPan) == 0.0);
  // Power modes (4.6), step modes (4.8), limit modes (4.3.5), host port (4.7).
  CHECK(r.ptu.feed("PHL THO PMH TML ") == "*\r\n*\r\n*\r\n*\r\n");
  CHECK(r.ptu.feed("PH TH PM TM ") ==
        "* Pan in LOW hold power mode\r\n* Tilt in OFF hold power mode\r\n"
        "* Pan in HIGH move power mode\r\n* Tilt in LOW move power mode\r\n");
  CHECK(r.ptu.feed("WPE WTH WP WT ") == "*\r\n*\r\n* E\r\n* H\r\n");
  CHECK(r.ptu.feed("PR ").find("seconds arc per") != std::string::npos);  // units unchanged
  CHECK(r.ptu.feed("LD L LE ") ==
        "*\r\n* Limit bounds are DISABLED (hard limits only: use care)\r\n*\r\n");
  CHECK(r.ptu.feed("@(9600,0,F) ") == "*\r\n");
  // Reset modes at power-up (D46 4.5.1) are stored; R re-homes.
  if (!s.e_series) CHECK(r.ptu.feed("RD RT RP RE ") == "*\r\n*\r\n*\r\n*\r\n");
  // Defaults (4.5.2): save, change, restore; factory.
  CHECK(r.ptu.feed("PS700 DS PS800 DR PS ") ==
        "*\r\n*\r\n*\r\n*\r\n* Target Pan speed is 700 positions/sec\r\n");
  CHECK(r.ptu.feed("DF PS PU ") == "*\r\n* Target Pan speed is " + n(s.speed) +
                                       " positions/sec\r\n* Maximum Pan speed is " +
                                       n(s.upper_speed) + " positions/sec\r\n");
}

TEST_CASE("PTU E-series: user limits, reset speed, continuous pan, encoder correction, axis reset",
          "[ptu][emulator]") {
  const PtuModel model = GENERATE(PtuModel::kE46, PtuModel::kD48E);
  INFO(ptu_model_name(model));
  Rig r(options(model, false, false));
  const PtuModelSpec& s = r.ptu.spec();
  CHECK(r.ptu.feed("PNU-100 PXU100 TNU-50 TXU50 ") == "*\r\n*\r\n*\r\n*\r\n");
  CHECK(r.ptu.feed("PNU PXU ") == "* -100\r\n* 100\r\n");
  CHECK(r.ptu.feed("PNU100 ") == "! Illegal Command Argument\r\n");  // must contain the origin
  CHECK(r.ptu.feed("PXU" + std::to_string(s.pan_max + 1) + " ") ==
        "! Maximum allowable Pan position is " + std::to_string(s.pan_max) + "\r\n");
  CHECK(r.ptu.feed("PP200 ") == "*\r\n");  // factory limits still in force
  CHECK(r.ptu.feed("LU L PP200 TP-60 PP50 ") ==
        "*\r\n* LU\r\n! Maximum allowable Pan position is 100\r\n"
        "! Minimum allowable Tilt position is -50\r\n*\r\n");
  CHECK(r.ptu.feed("PN ") == "* " + std::to_string(s.pan_min) + "\r\n");  // factory, unchanged
  CHECK(r.ptu.feed("RPS2000 RPS RTS3000 RTS ") == "*\r\n* 2000\r\n*\r\n* 3000\r\n");
  CHECK(r.ptu.feed("PCE PC PCD PC ") == "*\r\n* E\r\n*\r\n* D\r\n");
  CHECK(r.ptu.feed("CEC CE CED CE ") == "*\r\n* C\r\n*\r\n* D\r\n");
  CHECK(r.ptu.feed("O ") == "* 30.0,86,86,86\r\n");
  // B<pan>,<tilt>,<pan speed>,<tilt speed>: speeds and positions in one command.
  CHECK(r.ptu.feed("B40,-20,1000,900 PS TS PO TO ") == "*\r\n* 1000\r\n* 900\r\n* 40\r\n* -20\r\n");
  CHECK(r.ptu.feed("B1,2,3 ") == "! Illegal Command Argument\r\n");
  CHECK(r.ptu.feed("B0,0," + std::to_string(s.upper_speed + 1) + ",10 ") ==
        "! Pan speed cannot exceed " + std::to_string(s.upper_speed) + " positions/sec\r\n");
  CHECK(r.ptu.feed("LE PP3000 ") == "*\r\n*\r\n");
  r.wait_output(10s);
  CHECK(r.ptu.feed("RP ").empty());  // the pan axis re-homes now; the answer when it is done
  CHECK(r.wait_output() == "!P!P*\r\n");
  CHECK(r.ptu.feed("PP RT ") == "* 0\r\n");
  CHECK(r.wait_output() == "!T!T*\r\n");
}

TEST_CASE("PTU power-up feedback and echo are options; factory defaults verbose, echo on",
          "[ptu][emulator]") {
  Rig factory;
  CHECK(factory.ptu.feed("PP ") == "PP * Current Pan position is 0\r\n");
  CHECK(factory.ptu.feed("F ") == "F * ASCII verbose mode\r\n");
  CHECK(factory.ptu.feed("E ") == "E * Echoing ON\r\n");
  Rig quiet(options(PtuModel::kD46, false, false));
  CHECK(quiet.ptu.feed("PP ") == "* 0\r\n");
  CHECK(quiet.ptu.feed("E F ") == "* Echoing OFF\r\n* ASCII terse mode\r\n");
}

TEST_CASE("PTU echo, feedback and delimiters byte for byte; several commands on one line",
          "[ptu][emulator]") {
  const bool echo = GENERATE(false, true);
  const bool verbose = GENERATE(false, true);
  const char delim = GENERATE(' ', '\r', '\n');
  INFO("echo " << echo << " verbose " << verbose << " delimiter " << int(delim));
  Rig r(options(PtuModel::kD46, verbose, echo));
  const auto expect = [&](const std::string& token, const std::string& reply) {
    return (echo ? token + delim : std::string()) + (delim != ' ' ? "\n" : "") + reply + "\r\n";
  };
  const std::string line =
      std::string("pp") + delim + "TN" + delim + "PP100" + delim + "XY" + delim;
  CHECK(r.ptu.feed(line) ==
        expect("pp", verbose ? "* Current Pan position is 0" : "* 0") +
            expect("TN", verbose ? "* Minimum Tilt position is -7000" : "* -7000") +
            expect("PP100", "*") + expect("XY", "! Illegal Command"));
  // A command split across reads is answered once complete.
  CHECK(r.ptu.feed("T").empty());
  CHECK(r.ptu.feed(std::string("N") + delim) ==
        expect("TN", verbose ? "* Minimum Tilt position is -7000" : "* -7000"));
}

TEST_CASE("PTU ED is echoed, EE is not: the echo state when the command came in",
          "[ptu][emulator]") {
  Rig r(options(PtuModel::kD46, false, true));
  CHECK(r.ptu.feed("ED ") == "ED *\r\n");
  CHECK(r.ptu.feed("E ") == "* Echoing OFF\r\n");
  CHECK(r.ptu.feed("EE ") == "*\r\n");
  CHECK(r.ptu.feed("E ") == "E * Echoing ON\r\n");
  CHECK(r.ptu.feed("ED\r\n") == "ED\r\n*\r\n");  // the LF after CR is an empty command
}

TEST_CASE("PTU A echoes at once and answers * when the motion ends (slaved mode)",
          "[ptu][emulator]") {
  Rig r(options(PtuModel::kD46, false, true));
  CHECK(r.ptu.feed("S ") == "S *\r\n");
  CHECK(r.ptu.feed("PP3000 ") == "PP3000 *\r\n");
  CHECK_FALSE(r.ptu.stage().moving(Axis::kPan));  // slaved: waits for A
  CHECK(r.ptu.feed("PO ") == "PO * 3000\r\n");    // the desired position
  const TimePoint t0 = r.clock->now();
  CHECK(r.ptu.feed("A PP ") == "A ");  // echo only; "PP " waits behind the A like on the device
  CHECK(r.ptu.stage().moving(Axis::kPan));
  const std::string done = r.wait_output();
  // 3000 steps at 3000 steps/s with 12000 steps/s²: 1 s + 0.25 s.
  CHECK(std::chrono::duration<double>(r.clock->now() - t0).count() == Approx(1.25).margin(0.01));
  CHECK(done == "*\r\nPP * 3000\r\n");
}

TEST_CASE("PTU reset answers !T!T!P!P* when done; limit hits are reported", "[ptu][emulator]") {
  Rig r(options(PtuModel::kD46, false, false));
  r.ptu.feed("PP2000 ");
  r.wait_output(5s);
  CHECK(r.ptu.feed("R ") == "");
  CHECK(r.wait_output() == "!T!T!P!P*\r\n");
  CHECK(r.ptu.feed("PP PO ") == "* 0\r\n* 0\r\n");
  // With limits disabled a request beyond them drives into the hard stop: "!P" unasked.
  CHECK(r.ptu.feed("LD PP40000 ") == "*\r\n*\r\n");
  CHECK(r.wait_output(60s) == "!P");
  CHECK(r.ptu.feed("L ") == "* LD\r\n");
}

TEST_CASE("PTU velocity mode takes signed speeds", "[ptu][emulator]") {
  Rig r(options(PtuModel::kD46, false, false));
  r.ptu.feed("CV ");
  CHECK(r.ptu.feed("C ") == "* CV\r\n");
  CHECK(r.ptu.feed("PS-1000 ") == "*\r\n");
  CHECK(r.ptu.feed("PS-7000 ") == "! Pan speed cannot exceed 6000 positions/sec\r\n");
  r.clock->advance(1s);
  CHECK(r.ptu.feed("PD ") == "* -1000\r\n");
  CHECK(r.ptu.feed("PS0 CI ") == "*\r\n*\r\n");
}

TEST_CASE("PTU TCP banner names the PAN-TILT controller and Initializing, per model",
          "[ptu][emulator]") {
  for (PtuModel m : {PtuModel::kD46, PtuModel::kE46, PtuModel::kD48E}) {
    Rig r(options(m, true, true));
    const std::string banner = r.ptu.on_connect();
    CHECK(banner == r.ptu.spec().banner);
    CHECK(banner.find("PAN-TILT") != std::string::npos);
    CHECK(banner.find("Initializing...") != std::string::npos);
  }
}
