// Camera sources behind one interface: a live V4L2 camera (ViSP's grabber), a simulated camera
// (renders the rig at the stage's current readings) and a recorded sequence (core/io's format).
//
// A frame carries the monotonic time of its exposure and, when the source knows them, the stage
// readings at that time, so a measurement pairs an image with the angles it was taken at.
#pragma once

#include <visp3/core/vpImage.h>

#include <cstdint>
#include <optional>
#include <string>

#include "drivers/stage/stage.hpp"

namespace omni::drivers {

struct CameraFrame {
  vpImage<unsigned char> image;
  TimePoint stamp{};                   ///< exposure time on the monotonic clock
  std::uint64_t index = 0;             ///< 0, 1, 2 ... per source
  std::optional<AngleReading> angles;  ///< stage readings at exposure, if known
};

class CameraSource {
 public:
  virtual ~CameraSource() = default;
  /// The next frame. std::nullopt only at the end of a finite source (a recording).
  /// TimeoutError if none came by `deadline`; DeviceError if the camera is gone.
  virtual std::optional<CameraFrame> grab(Deadline deadline) = 0;
  virtual std::string describe() const = 0;
};

}  // namespace omni::drivers
