#include "drivers/camera/sim_camera_source.hpp"

#include "core/common/error.hpp"

namespace omni::drivers {

SimCameraSource::SimCameraSource(Stage& stage, Render render, unsigned width_px, unsigned height_px)
    : stage_(stage), render_(std::move(render)), width_px_(width_px), height_px_(height_px) {
  if (!render_) throw InvalidArgument("simulated camera: no renderer");
  if (width_px_ == 0 || height_px_ == 0) throw InvalidArgument("simulated camera: zero size");
}

std::optional<CameraFrame> SimCameraSource::grab(Deadline deadline) {
  CameraFrame frame;
  // The image is allocated first, so that the readings are taken right before the renderer asks
  // for the pose (a 5 MP allocation takes ~1.5 ms: at 0.3 rad/s that is 0.5 mrad of motion).
  frame.image.resize(height_px_, width_px_, 0);
  frame.angles = stage_.angles(deadline);
  frame.stamp = frame.angles->stamp;
  frame.index = next_index_++;
  render_(*frame.angles, frame.image);
  if (frame.image.getWidth() != width_px_ || frame.image.getHeight() != height_px_) {
    throw InvalidArgument("simulated camera: the renderer changed the image size");
  }
  return frame;
}

}  // namespace omni::drivers
