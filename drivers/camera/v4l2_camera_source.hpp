// A live camera through Video4Linux2 (ViSP's vpV4l2Grabber), greyscale.
//
// Opening fails with DeviceError when the device is missing or not a capture device. ViSP's
// acquire() has no deadline of its own (it waits in select() with its internal timeout): grab()
// checks the deadline before and after and throws TimeoutError when it has passed.
#pragma once

#include <memory>
#include <string>

#include "drivers/camera/camera_source.hpp"

class vpV4l2Grabber;

namespace omni::drivers {

class V4l2CameraSource : public CameraSource {
 public:
  /// Opens `device` (e.g. /dev/video0); `scale` 1 = full resolution, 2 = half, ... (ViSP).
  explicit V4l2CameraSource(const std::string& device, unsigned scale = 1);
  ~V4l2CameraSource() override;

  std::optional<CameraFrame> grab(Deadline deadline) override;
  std::string describe() const override { return "V4L2 camera " + device_; }

 private:
  std::string device_;
  std::unique_ptr<vpV4l2Grabber> grabber_;
  std::uint64_t next_index_ = 0;
};

}  // namespace omni::drivers
