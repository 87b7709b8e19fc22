// Stage URIs: one string names a stage and how to reach it (docs/drivers.md "Stage URIs").
//
//   sim:                                  the simulated stage (defaults of SimStageOptions)
//   sim:?rig=FILE&seed=N                  ... with the rig file's stage (see open_stage)
//   ptu:///dev/ttyUSB0?baud=9600          FLIR PTU on a serial port (baud default 9600)
//   ptu+tcp://HOST:4000                   FLIR PTU on TCP (waits for its banner)
//   pelco:///dev/ttyS0?addr=1&baud=2400   Pelco-D head on a serial port (addr 1, baud 2400 default;
//                                         &tilt=wrapped|inverted|signed, &max_speed_deg_s=40)
//   pelco+tcp://HOST:PORT?addr=1          Pelco-D head behind a TCP serial server
#pragma once

#include <map>
#include <memory>
#include <string>

#include "drivers/stage/stage.hpp"

namespace omni::drivers {

struct StageUri {
  std::string scheme;  ///< sim, ptu, ptu+tcp, pelco, pelco+tcp
  std::string path;    ///< device path for serial schemes
  std::string host;    ///< for +tcp schemes
  int port = 0;
  std::map<std::string, std::string> params;

  /// Parses `text`; InvalidArgument naming the bad part (scheme, host, port, parameter).
  static StageUri parse(const std::string& text);
  /// An integer parameter, `fallback` when absent; InvalidArgument naming it when malformed.
  long integer(const std::string& key, long fallback) const;
  double number(const std::string& key, double fallback) const;
  std::string text(const std::string& key, const std::string& fallback) const;
  std::string original;
};

/// Opens the stage a URI names, initialised before `deadline`. InvalidArgument for a bad URI,
/// DeviceError / TimeoutError when the device cannot be reached.
std::unique_ptr<Stage> open_stage(const std::string& uri,
                                  Deadline deadline = deadline_in(std::chrono::seconds(5)));

}  // namespace omni::drivers
