// Frames of a recorded sequence (core/io/sequence.hpp, docs/formats.md "sequence") as a camera
// source: one camera's frames in manifest order, each with the encoder readings recorded with it.
#pragma once

#include <string>
#include <vector>

#include "drivers/camera/camera_source.hpp"

namespace omni::drivers {

class RecordedCameraSource : public CameraSource {
 public:
  /// Reads `dir`/manifest.json (FormatError naming the file and field). `camera` selects which
  /// camera's frames to play ("main" is the camera on the stage). With `realtime`, grab() waits
  /// until each frame's recorded time (relative to the first grab) and throws TimeoutError when
  /// that is after the deadline; otherwise frames come as fast as they are asked for.
  explicit RecordedCameraSource(const std::string& dir, const std::string& camera = "main",
                                bool realtime = false);

  /// The next frame: its image (FormatError if unreadable), stamp = start + recorded time, and
  /// the recorded readings. std::nullopt after the last frame.
  std::optional<CameraFrame> grab(Deadline deadline) override;
  std::string describe() const override;
  std::size_t size() const { return frames_.size(); }

 private:
  struct Entry {
    std::string image_path;
    double time_s = 0;
    double pan_rad = 0, tilt_rad = 0;
  };
  std::string dir_, camera_;
  bool realtime_;
  std::vector<Entry> frames_;
  std::size_t next_ = 0;
  std::optional<TimePoint> start_;
};

}  // namespace omni::drivers
