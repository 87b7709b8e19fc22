// What an emulator server serves: a device that turns received bytes into the bytes it answers,
// backed by a SimStage. Implementations: PtuEmulator, PelcoEmulator. Not thread-safe; the
// EmulatorServer calls it from its one thread.
#pragma once

#include <memory>
#include <string>
#include <string_view>

#include "drivers/sim/sim_stage.hpp"

namespace omni::drivers {

class DeviceEmulator {
 public:
  virtual ~DeviceEmulator() = default;
  /// Bytes sent when a TCP client connects (a banner), "" for none.
  virtual std::string on_connect() = 0;
  /// Consumes received bytes; returns what the device answers now, as ONE write.
  virtual std::string feed(std::string_view bytes) = 0;
  /// Called every few milliseconds; returns output that became due (the end of an awaited
  /// motion, the end of a reset), "" for none.
  virtual std::string poll() = 0;
  /// The unasked report of a limit hit on `axis`, "" if the protocol has none.
  virtual std::string limit_report(Axis axis) = 0;
  /// Forgets partial input (the line was cut).
  virtual void on_disconnect() = 0;
  virtual SimStage& stage() = 0;
  /// "ptu" or "pelco".
  virtual std::string kind() const = 0;
};

}  // namespace omni::drivers
