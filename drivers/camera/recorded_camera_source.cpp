#include "drivers/camera/recorded_camera_source.hpp"

#include <visp3/core/vpException.h>
#include <visp3/io/vpImageIo.h>

#include <thread>

#include "core/common/error.hpp"
#include "core/io/sequence.hpp"

namespace omni::drivers {

RecordedCameraSource::RecordedCameraSource(const std::string& dir, const std::string& camera,
                                           bool realtime)
    : dir_(dir), camera_(camera), realtime_(realtime) {
  const io::Sequence sequence = io::read_sequence(dir);
  if (!sequence.info.cameras.count(camera)) {
    throw InvalidArgument("recorded sequence " + dir + " has no camera '" + camera + "'");
  }
  for (const io::SequenceFrame& f : sequence.frames) {
    if (f.camera != camera) continue;
    frames_.push_back({sequence.path_of(f.image), f.time_s, f.pan_reading_rad, f.tilt_reading_rad});
  }
}

std::string RecordedCameraSource::describe() const {
  return "recorded sequence " + dir_ + " (camera " + camera_ + ", " +
         std::to_string(frames_.size()) + " frames)";
}

std::optional<CameraFrame> RecordedCameraSource::grab(Deadline deadline) {
  if (next_ >= frames_.size()) return std::nullopt;
  const Entry& e = frames_[next_];
  if (!start_)
    start_ = SteadyClock::now() - std::chrono::duration_cast<SteadyClock::duration>(
                                      std::chrono::duration<double>(e.time_s));
  const TimePoint stamp = *start_ + std::chrono::duration_cast<SteadyClock::duration>(
                                        std::chrono::duration<double>(e.time_s));
  if (realtime_) {
    if (stamp > deadline) throw TimeoutError(describe() + ": next frame is due after the deadline");
    std::this_thread::sleep_until(stamp);
  }
  CameraFrame frame;
  try {
    vpImageIo::read(frame.image, e.image_path);
  } catch (const vpException& ex) {
    throw FormatError(e.image_path, "", "cannot read the image: " + ex.getStringMessage());
  }
  frame.stamp = stamp;
  frame.index = next_;
  frame.angles = AngleReading{e.pan_rad, e.tilt_rad, stamp};
  ++next_;
  return frame;
}

}  // namespace omni::drivers
