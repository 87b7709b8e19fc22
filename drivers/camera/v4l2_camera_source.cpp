#include "drivers/camera/v4l2_camera_source.hpp"

#include <visp3/core/vpConfig.h>
#include <visp3/core/vpException.h>

#include "core/common/error.hpp"

#if defined(VISP_HAVE_V4L2)
#include <sys/stat.h>
#include <visp3/sensor/vpV4l2Grabber.h>
#endif

namespace omni::drivers {

#if defined(VISP_HAVE_V4L2)

V4l2CameraSource::V4l2CameraSource(const std::string& device, unsigned scale) : device_(device) {
  struct stat st {};
  if (::stat(device.c_str(), &st) != 0 || !S_ISCHR(st.st_mode)) {
    throw DeviceError("V4L2 camera " + device + ": no such video device");
  }
  if (scale == 0) throw InvalidArgument("V4L2 camera: scale must be >= 1");
  try {
    grabber_ = std::make_unique<vpV4l2Grabber>();
    grabber_->setDevice(device);
    grabber_->setScale(scale);
    vpImage<unsigned char> probe;
    grabber_->open(probe);
  } catch (const vpException& e) {
    grabber_.reset();
    throw DeviceError("V4L2 camera " + device + ": " + e.getStringMessage());
  }
}

V4l2CameraSource::~V4l2CameraSource() {
  if (grabber_) {
    try {
      grabber_->close();
    } catch (const vpException&) {
      // closing a device that already went away: nothing left to release
    }
  }
}

std::optional<CameraFrame> V4l2CameraSource::grab(Deadline deadline) {
  if (SteadyClock::now() >= deadline) throw TimeoutError(describe() + ": deadline already passed");
  CameraFrame frame;
  try {
    grabber_->acquire(frame.image);
  } catch (const vpException& e) {
    throw DeviceError(describe() + ": " + e.getStringMessage());
  }
  frame.stamp = SteadyClock::now();
  if (frame.stamp > deadline) throw TimeoutError(describe() + ": no frame before the deadline");
  frame.index = next_index_++;
  return frame;
}

#else

V4l2CameraSource::V4l2CameraSource(const std::string& device, unsigned) : device_(device) {
  throw DeviceError("V4L2 camera " + device + ": this ViSP was built without V4L2");
}
V4l2CameraSource::~V4l2CameraSource() = default;
std::optional<CameraFrame> V4l2CameraSource::grab(Deadline) {
  throw DeviceError(describe() + ": no V4L2 support");
}

#endif

}  // namespace omni::drivers
