// A simulated camera: each grab reads the stage's angles and asks a renderer for the image at
// them. The renderer is a callback so drivers/ does not depend on core/sim; the simulation
// library provides it (e.g. a lambda around its rig renderer).
#pragma once

#include <functional>
#include <memory>

#include "drivers/camera/camera_source.hpp"

namespace omni::drivers {

class SimCameraSource : public CameraSource {
 public:
  /// Renders `image` (already width×height) for the stage readings `angles`. May throw; the
  /// error passes through grab().
  using Render = std::function<void(const AngleReading& angles, vpImage<unsigned char>& image)>;

  /// `stage` must outlive this source. InvalidArgument for a zero size or an empty renderer.
  SimCameraSource(Stage& stage, Render render, unsigned width_px, unsigned height_px);

  std::optional<CameraFrame> grab(Deadline deadline) override;
  std::string describe() const override { return "simulated camera on " + stage_.describe(); }

 private:
  Stage& stage_;
  Render render_;
  unsigned width_px_, height_px_;
  std::uint64_t next_index_ = 0;
};

}  // namespace omni::drivers
