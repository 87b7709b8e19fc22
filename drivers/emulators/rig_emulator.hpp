// A whole rig emulated over real protocols, in one process (docs/drivers.md "The emulated rig"):
// the rig's stage behind the PTU emulator on TCP, and the rig's main camera as a GigE Vision
// device (GigeCameraEmulator) whose pixels are the rig rendered (core/sim) at the stage's TRUE
// pose during each exposure. A client drives both exactly as it would a real rig: the PTU driver
// over TCP, the GenICam source over GVCP/GVSP.
//
// Each frame: the exposure starts when the frame is due; the stage's true angles (its position on
// the PTU's step grid, see ptu_step_arcsec) are read then and once the exposure time has passed
// (the simulator's thread waits it out), and the image is the average of renders at evenly spaced
// instants of the exposure, the angles interpolated between the two readings: motion during the
// exposure blurs the image as on a camera. The number of renders follows the target's image motion
// (one per 0.5 px, at most max_blur_renders; one when the target moves less than 0.5 px);
// RigCameraRenderer makes the image (rig_camera_renderer.hpp), straight into the frame buffer;
// a frame whose scene has not changed (the stage still on its step) reuses the last render. The
// frame is stamped with the exposure START on this host's CLOCK_REALTIME (nanoseconds), so a client
// names it `timestamp=exposure_start&clock=host`. The target is the rig's static target `target`,
// or a target moving as `moving_target` says, whose time 0 is the first frame after the client
// starts an acquisition. With `truth_log` every frame's truth is appended to a CSV (frame id,
// mid-exposure Unix time, the target's reference point in R [mm], true angles [deg]) so a client's
// measurements can be judged against it.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "core/geometry/rigid.hpp"
#include "drivers/emulators/fault_spec.hpp"
#include "drivers/emulators/gige_camera_emulator.hpp"

namespace omni::drivers {

class EmulatorServer;
class SimStage;

struct RigEmulatorOptions {
  std::string rig_file;                 ///< the rig (core/sim's format); required
  std::string ptu_tcp = "127.0.0.1:0";  ///< HOST:PORT of the PTU (port 0: any free port)
  FaultSpec ptu_faults;
  GigeCameraEmulatorOptions camera;  ///< interface and serial of the GigE Vision camera
  std::string target;                ///< the rig's static target shown ("": its link target)
  /// ref_from_target at t seconds since the acquisition started; nullopt while hidden. Replaces
  /// `target` when set.
  std::function<std::optional<Rigid3d>(double t_s)> moving_target;
  /// The PTU's step [arc-seconds] (the PTU-D46's, which the emulated unit has). A PTU turns
  /// stepper motors: its shaft stands on a step, the step count it reports. The camera is
  /// rendered at the stage's exact encoder position rounded to a step (then the encoder model), so
  /// a reading off by its quantisation is not what the emulated camera sees.
  double ptu_step_arcsec = 23.142857;
  std::string truth_log;     ///< CSV path, "" for none
  int max_blur_renders = 8;  ///< renders per frame at most (motion blur)
  void check() const;
};

class RigEmulator {
 public:
  /// InvalidArgument for bad options, FormatError for a bad rig file, DeviceError when a port or
  /// the GigE Vision interface cannot be served.
  explicit RigEmulator(RigEmulatorOptions options);
  ~RigEmulator();
  RigEmulator(const RigEmulator&) = delete;
  RigEmulator& operator=(const RigEmulator&) = delete;

  /// "HOST:PORT" of the PTU.
  std::string ptu_endpoint() const;
  /// The camera's GenICam id ("Aravis-Fake-OMNI1").
  std::string camera_id() const;
  /// The emulated stage (ground truth).
  SimStage& stage();

  struct Stats {
    std::uint64_t frames = 0;
    std::uint64_t renders = 0;  ///< renders made (more than frames when blurring)
    /// Frames that reused the frame before's render (the same scene), with fresh noise.
    std::uint64_t reused_frames = 0;
    double fill_s_mean = 0, fill_s_max = 0;
    std::uint64_t fill_errors = 0;
    std::string last_error;
  };
  Stats stats() const;

  void stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace omni::drivers
