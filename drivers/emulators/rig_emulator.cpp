#include "drivers/emulators/rig_emulator.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <mutex>
#include <thread>
#include <vector>

#include "core/common/error.hpp"
#include "core/sim/render.hpp"
#include "core/sim/rig.hpp"
#include "drivers/camera/mono_pixels.hpp"
#include "drivers/emulators/rig_camera_renderer.hpp"
#include "drivers/emulators/start_emulator.hpp"
#include "drivers/sim/rig_stage_options.hpp"
#include "drivers/sim/sim_stage.hpp"

namespace omni::drivers {
namespace {

using Seconds = std::chrono::duration<double>;

constexpr double kBlurStepPx = 0.5;        // one render per this much image motion of the target
constexpr double kMaxExposureWaitS = 0.5;  // longer exposures are rendered from two readings

SteadyClock::duration seconds(double s) {
  return std::chrono::duration_cast<SteadyClock::duration>(Seconds(s));
}

}  // namespace

void RigEmulatorOptions::check() const {
  if (rig_file.empty()) throw InvalidArgument("rig emulator: no rig file");
  camera.check();
  if (!(ptu_step_arcsec > 0) || !std::isfinite(ptu_step_arcsec)) {
    throw InvalidArgument("rig emulator: ptu_step_arcsec must be > 0");
  }
  if (max_blur_renders < 1 || max_blur_renders > 64) {
    throw InvalidArgument("rig emulator: max_blur_renders must be in 1..64");
  }
}

struct RigEmulator::Impl {
  RigEmulatorOptions options;
  sim::Rig rig;
  Rigid3d static_ref_from_target = Rigid3d::Identity();
  std::unique_ptr<EmulatorServer> ptu;
  std::unique_ptr<GigeCameraEmulator> camera;
  std::unique_ptr<RigCameraRenderer> renderer;

  // Used on the camera simulator's thread only.
  std::uint64_t acquisition = 0;
  TimePoint origin{};
  std::vector<unsigned char> narrow;  ///< a Mono16 frame's 8-bit pixels before widening

  mutable std::mutex mutex;  ///< guards the counters and the truth log
  std::uint64_t renders = 0;
  std::uint64_t reused_frames = 0;
  std::ofstream truth;

  std::optional<Rigid3d> ref_from_target(TimePoint t) const {
    if (!options.moving_target) return static_ref_from_target;
    return options.moving_target(Seconds(t - origin).count());
  }

  // The camera's true pose at t from true angles read at a and b (linear between them).
  Rigid3d ref_from_cam(const AngleReading& a, const AngleReading& b, TimePoint t) const {
    const double span = Seconds(b.stamp - a.stamp).count();
    const double w = span > 0 ? std::clamp(Seconds(t - a.stamp).count() / span, 0.0, 1.0) : 0.0;
    return rig.stage.ref_from_cam(a.pan_rad + w * (b.pan_rad - a.pan_rad),
                                  a.tilt_rad + w * (b.tilt_rad - a.tilt_rad));
  }

  /// The stage's true angles now: its exact encoder position on the PTU's step grid, through the
  /// rig's encoder models.
  AngleReading true_angles() const {
    const AngleReading exact = ptu->stage().exact_readings();
    const double step = options.ptu_step_arcsec * M_PI / (180.0 * 3600.0);
    return {rig.stage.encoder1.true_from_reading(step * std::round(exact.pan_rad / step)),
            rig.stage.encoder2.true_from_reading(step * std::round(exact.tilt_rad / step)),
            exact.stamp};
  }

  /// The target's pose in the camera at t, nullopt while hidden or behind the camera.
  std::optional<Rigid3d> cam_from_target(const AngleReading& a, const AngleReading& b,
                                         TimePoint t) const {
    const auto target = ref_from_target(t);
    if (!target) return std::nullopt;
    const Rigid3d c = ref_from_cam(a, b, t).inverse() * *target;
    if (!(c.translation().z() > 0)) return std::nullopt;
    return c;
  }

  // How far the target's corner dots move in the image over the exposure [px] (0 if not seen).
  double image_motion_px(const AngleReading& a, const AngleReading& b, TimePoint t0,
                         TimePoint t1) const {
    const auto s0 = cam_from_target(a, b, t0), s1 = cam_from_target(a, b, t1);
    if (!s0 || !s1) return 0.0;
    const DotTarget& d = rig.target;
    const double wx = (d.cols - 1) * d.pitch_m, wy = (d.rows - 1) * d.pitch_m;
    double most = 0;
    for (const Eigen::Vector3d& corner : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(wx, 0, 0),
                                          Eigen::Vector3d(0, wy, 0), Eigen::Vector3d(wx, wy, 0)}) {
      const vpImagePoint p0 = sim::project_point(rig.main.intrinsics, *s0 * corner);
      const vpImagePoint p1 = sim::project_point(rig.main.intrinsics, *s1 * corner);
      most = std::max(most, vpImagePoint::distance(p0, p1));
    }
    return most;
  }

  std::int64_t fill(const GigeFrameRequest& r, std::uint8_t* data, std::size_t size) {
    if (r.acquisition != acquisition) {  // a new acquisition: the moving target starts again
      acquisition = r.acquisition;
      origin = r.due;
    }
    const std::optional<MonoFormat> format = mono_format_from_code(r.pixel_format);
    if (format != MonoFormat::kMono8 && format != MonoFormat::kMono16) {
      throw InvalidArgument("the emulated camera serves Mono8 and Mono16 only");
    }
    const AngleReading a = true_angles();
    const double exposure = r.exposure_s;
    const TimePoint t0 = a.stamp, t1 = a.stamp + seconds(exposure);
    if (exposure > 0 && exposure <= kMaxExposureWaitS) std::this_thread::sleep_until(t1);
    const AngleReading b = exposure > 0 ? true_angles() : a;

    const double motion = exposure > 0 ? image_motion_px(a, b, t0, t1) : 0.0;
    const int k_renders =
        std::clamp(static_cast<int>(std::ceil(motion / kBlurStepPx)), 1, options.max_blur_renders);
    std::vector<std::optional<Rigid3d>> samples;
    for (int k = 0; k < k_renders; ++k) {
      samples.push_back(cam_from_target(a, b, t0 + seconds(exposure * (k + 0.5) / k_renders)));
    }
    // The client's region of the sensor, in its pixel format; black outside the rig's image.
    const bool wide = format == MonoFormat::kMono16;
    const std::size_t pixels = static_cast<std::size_t>(r.width) * r.height;
    if (size < pixels * (wide ? 2 : 1)) {
      throw InvalidArgument("the frame buffer is smaller than its region");
    }
    const RigCameraRenderer::Region region{r.offset_x, r.offset_y, r.width, r.height};
    const std::uint64_t reused_before = renderer->reused();
    if (!wide) {
      renderer->render(samples, region, data);
    } else {
      narrow.resize(pixels);
      renderer->render(samples, region, narrow.data());
      for (std::size_t i = 0; i < pixels; ++i) {
        data[2 * i] = narrow[i];  // little endian: v·257 spans the 16 bits, its high byte is v
        data[2 * i + 1] = narrow[i];
      }
    }

    const TimePoint mid = t0 + (t1 - t0) / 2;
    std::lock_guard<std::mutex> lock(mutex);
    if (renderer->reused() == reused_before) {
      renders += static_cast<std::uint64_t>(k_renders);
    } else {
      ++reused_frames;
    }
    if (truth.is_open()) {
      const auto target = ref_from_target(mid);
      const AngleReading am{a.pan_rad + 0.5 * (b.pan_rad - a.pan_rad),
                            a.tilt_rad + 0.5 * (b.tilt_rad - a.tilt_rad), mid};
      truth << r.frame_id << "," << std::fixed << std::setprecision(6) << unix_seconds(mid) << ",";
      if (target) {
        const Eigen::Vector3d p = *target * rig.target.reference_point_in_target * 1e3;
        truth << std::setprecision(4) << p.x() << "," << p.y() << "," << p.z();
      } else {
        truth << ",,";
      }
      truth << "," << std::setprecision(6) << am.pan_rad * 180 / M_PI << ","
            << am.tilt_rad * 180 / M_PI << "," << k_renders << "\n";
      truth.flush();
    }
    // The device clock is this host's CLOCK_REALTIME; the stamp marks the exposure start.
    return static_cast<std::int64_t>(std::llround(unix_seconds(t0) * 1e9));
  }
};

RigEmulator::RigEmulator(RigEmulatorOptions options) : impl_(std::make_unique<Impl>()) {
  options.check();
  Impl& m = *impl_;
  m.options = std::move(options);
  m.rig = sim::load_rig(m.options.rig_file);
  m.renderer = std::make_unique<RigCameraRenderer>(m.rig);
  if (!m.options.moving_target) {
    m.static_ref_from_target =
        m.rig.static_target(m.options.target.empty() ? m.rig.link_target : m.options.target)
            .ref_from_target;
  }
  if (!m.options.truth_log.empty()) {
    m.truth.open(m.options.truth_log, std::ios::out | std::ios::trunc);
    if (!m.truth) throw InvalidArgument("rig emulator: cannot write " + m.options.truth_log);
    m.truth << "frame_id,t_mid_unix_s,x_mm,y_mm,z_mm,true_pan_deg,true_tilt_deg,renders\n";
  }
  EmulatorConfig ptu;
  ptu.kind = "ptu";
  ptu.pty = false;
  ptu.tcp = m.options.ptu_tcp;
  ptu.faults = m.options.ptu_faults;
  ptu.stage = sim_options_from_rig(m.options.rig_file);
  m.ptu = start_emulator(ptu);
  m.camera = std::make_unique<GigeCameraEmulator>(
      m.options.camera, [&m](const GigeFrameRequest& r, std::uint8_t* data, std::size_t size) {
        return m.fill(r, data, size);
      });
}

RigEmulator::~RigEmulator() { stop(); }

void RigEmulator::stop() {
  if (impl_->camera) impl_->camera->stop();
  if (impl_->ptu) impl_->ptu->stop();
}

std::string RigEmulator::ptu_endpoint() const { return impl_->ptu->endpoint(); }
std::string RigEmulator::camera_id() const { return impl_->camera->device_id(); }
SimStage& RigEmulator::stage() { return impl_->ptu->stage(); }

RigEmulator::Stats RigEmulator::stats() const {
  const GigeCameraEmulator::Stats c = impl_->camera->stats();
  Stats s;
  s.frames = c.frames;
  s.fill_s_mean = c.frames ? c.fill_s_total / static_cast<double>(c.frames) : 0.0;
  s.fill_s_max = c.fill_s_max;
  s.fill_errors = c.fill_errors;
  s.last_error = c.last_error;
  std::lock_guard<std::mutex> lock(impl_->mutex);
  s.renders = impl_->renders;
  s.reused_frames = impl_->reused_frames;
  return s;
}

}  // namespace omni::drivers
