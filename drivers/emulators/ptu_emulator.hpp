// An emulator of a FLIR / Directed Perception PTU (PTU-D46 family) speaking its ASCII protocol
// (drivers/protocol/ptu_protocol.hpp, docs/drivers.md) over a SimStage, behaving like the device:
//  - echo on at power-up; ED / EE switch it, E answers "* Echoing ON" / "* Echoing OFF";
//  - commands end with space, CR or LF and are case-insensitive; with echo on the token and its
//    delimiter come first, then the reply; a CR- or LF-ended command gets a LF before its reply;
//  - echo and reply leave in one write; for A the echo goes at once and "*" when motion ends;
//  - terse (FT) replies "*" / "* <value>"; verbose (FV) ones use the manual's phrases;
//  - out-of-range requests are refused with the manual's wording, never clamped;
//  - R answers "!T!T!P!P*" when the re-homing is done;
//  - a TCP client gets a banner with "PAN-TILT" and an "Initializing..." line.
#pragma once

#include <optional>
#include <string>

#include "drivers/emulators/device_emulator.hpp"

namespace omni::drivers {

struct PtuEmulatorOptions {
  double pan_arcsec_per_step = 23.142857;   ///< resolution (PR), arc-seconds per position
  double tilt_arcsec_per_step = 23.142857;  ///< resolution (TR)
  long pan_min = -27999, pan_max = 27999;   ///< PN / PX [steps] (±180°)
  long tilt_min = -7000, tilt_max = 7000;   ///< TN / TX [steps] (±45°)
  long upper_speed = 6000;                  ///< PU / TU [steps/s]
  long lower_speed = 0;                     ///< PL / TL [steps/s]
  long speed = 3000;                        ///< initial PS / TS [steps/s]
  long accel = 12000;                       ///< initial PA / TA [steps/s²]
  long max_accel = 40000;                   ///< largest accepted PA / TA [steps/s²]
  void check() const;
};

class PtuEmulator : public DeviceEmulator {
 public:
  /// `base` gives the stage's encoder models, noise and clock; the travel limits and speeds are
  /// set from `options`.
  explicit PtuEmulator(PtuEmulatorOptions options = {}, SimStageOptions base = {},
                       std::shared_ptr<StageClock> clock = nullptr);

  std::string on_connect() override;
  std::string feed(std::string_view bytes) override;
  std::string poll() override;
  std::string limit_report(Axis axis) override { return axis == Axis::kPan ? "!P" : "!T"; }
  void on_disconnect() override { input_.clear(); }
  SimStage& stage() override { return *stage_; }
  std::string kind() const override { return "ptu"; }

  static constexpr const char* kVersion =
      "Pan-Tilt Controller v3.0.0 (omnimeter emulator, PTU-D46 command set)";

 private:
  enum class Wait { kNone, kAwait, kReset };
  /// Runs one command token; returns the reply text without CR LF (e.g. "* 1000").
  std::string execute(const std::string& token);
  std::string position_command(Axis axis, const std::optional<long>& arg, bool offset);
  std::string speed_command(Axis axis, const std::optional<long>& arg);
  std::string reply(const std::string& terse, const std::string& verbose) const;
  long steps_now(Axis axis);
  double step_rad(Axis axis) const;
  bool motion_done();

  PtuEmulatorOptions options_;
  std::unique_ptr<SimStage> stage_;
  std::string input_;
  bool echo_ = true;
  bool verbose_ = false;
  bool slaved_ = false;
  bool velocity_mode_ = false;
  bool limits_enabled_ = true;
  long speed_[2];
  long accel_[2];
  std::optional<long> pending_[2];  ///< slaved-mode targets awaiting A [steps]
  Wait wait_ = Wait::kNone;
  bool limit_seen_[2] = {false, false};  ///< at_limit at the last poll, to report rising edges
};

}  // namespace omni::drivers
