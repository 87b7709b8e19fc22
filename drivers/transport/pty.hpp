// A pseudo-terminal pair in raw mode, for emulators and tests: the emulator serves the master,
// a driver opens slave_path() like any serial port.
#pragma once

#include <string>

namespace omni::drivers {

class PseudoTerminal {
 public:
  /// openpty() in raw mode; DeviceError if the system has none left. The slave stays open in this
  /// object too, so the master sees no hang-up while no client has it open.
  PseudoTerminal();
  ~PseudoTerminal();
  PseudoTerminal(const PseudoTerminal&) = delete;
  PseudoTerminal& operator=(const PseudoTerminal&) = delete;

  int master_fd() const { return master_; }
  const std::string& slave_path() const { return slave_path_; }
  /// Discards bytes queued in both directions (a line that was cut).
  void flush();

 private:
  int master_ = -1;
  int slave_ = -1;
  std::string slave_path_;
};

}  // namespace omni::drivers
