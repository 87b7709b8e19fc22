// Faults an emulator injects on demand (docs/drivers.md "Faults"). The text form, for
// `omnimeter emulate --faults SPEC`, is a comma-separated list of items:
//   drop=P          each reply is dropped with probability P (0..1)
//   corrupt=P       each reply has one byte's top bit flipped with probability P
//   delay=MS        every reply leaves MS milliseconds late
//   disconnect=N    after the N-th received chunk the link drops once: TCP closes the client's
//                   connection; a pty goes silent (input discarded) for outage=MS
//   outage=MS       how long a pty disconnect lasts (default 500)
//   stuck=AXIS      the axis (pan or tilt) stops following its commands
//   limit=AXIS@MS   a spontaneous limit report for AXIS, MS milliseconds after the faults apply
//   seed=N          the random draws' seed (default 1)
// e.g. "drop=0.1,delay=50,seed=7". The empty string is no fault.
#pragma once

#include <chrono>
#include <optional>
#include <string>

#include "drivers/stage/stage.hpp"

namespace omni::drivers {

struct FaultSpec {
  double drop_probability = 0;
  double corrupt_probability = 0;
  std::chrono::milliseconds delay{0};
  int disconnect_after = 0;  ///< 0: never
  std::chrono::milliseconds outage{500};
  std::optional<Axis> stuck;
  std::optional<Axis> limit_axis;
  std::chrono::milliseconds limit_after{0};
  unsigned long long seed = 1;

  /// Parses the text form; InvalidArgument naming the bad item.
  static FaultSpec parse(const std::string& text);
  bool any() const;
};

}  // namespace omni::drivers
