// The real instrument: a stage, a camera source, the vision (detect + pose with covariance) and
// the measurement (p_R = M1·M2·T_CW·q_W with Σ_p; docs/uncertainty.md "The measured point"), and
// tracking (plugin/tracking's LiveTracker on the same stage and camera).
//
// Devices come from the session: the stage from its URI (drivers' open_stage: PTU or Pelco-D on
// a serial port or TCP), the camera from its source:
//   "genicam://..."     a GigE Vision / USB3 Vision camera through Aravis (drivers'
//                       genicam_settings.hpp), intrinsics from "camera_model";
//   "v4l2:/dev/videoN"  a live camera (ViSP's V4L2 grabber), intrinsics from "camera_model";
//   "sim"               the simulated reference rig's main camera (core/sim renderer). With the
//                       stage "sim:" the stage is the in-process SimStage built from the rig's
//                       TRUE kinematics and the image is rendered at its true pose. With any other
//                       stage (e.g. the PTU emulator over TCP) the image is rendered at the true
//                       angles the readings stand for (the rig's encoder model), so the device's
//                       reading quantisation is not seen by the simulated camera.
// The measured target in a simulation is the rig's static target `sim_target` (default: the
// link target), or a target moving along `sim_trajectory` (time from the session's opening and
// from each track_start). Only the calibration comes from the session's calibration file.
// Every user of the stage (this instrument, the camera source, the tracker) goes through one
// HaltableStage, so halt() reaches the device from any thread while a move runs.
#include "plugin/session/rig_instrument.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <filesystem>
#include <mutex>
#include <sstream>

#include "core/calibration/calibration_file.hpp"
#include "core/check/check_targets.hpp"
#include "core/kinematics/angle_limits.hpp"
#include "core/measure/frame_measurement.hpp"
#include "core/sim/render.hpp"
#include "core/sim/rig.hpp"
#include "core/vision/dot_detector.hpp"
#include "core/vision/target_file.hpp"
#include "core/vision/visp_camera.hpp"
#include "drivers/camera/exposure_readings.hpp"
#include "drivers/camera/genicam_camera_source.hpp"
#include "drivers/camera/sim_camera_source.hpp"
#include "drivers/camera/v4l2_camera_source.hpp"
#include "drivers/devices/stage_uri.hpp"
#include "drivers/sim/rig_stage_options.hpp"
#include "drivers/sim/sim_stage.hpp"
#include "plugin/session/haltable_stage.hpp"
#include "plugin/session/session.hpp"
#include "plugin/tracking/live_tracker.hpp"
#include "plugin/tracking/trajectory.hpp"

namespace omni {
namespace {

constexpr auto kMoveTimeout = std::chrono::seconds(30);
constexpr auto kQueryTimeout = std::chrono::seconds(2);
constexpr double kSimFrameRateHz = 15.0;  ///< the renderer's pace on a 2-core machine

double now_unix_s() { return drivers::unix_seconds(drivers::SteadyClock::now()); }

/// The simulated world of a "sim" camera: where the measured target is, as time goes on.
/// Thread-safe (the tracking thread renders while the session thread may ask for the truth).
class SimWorld {
 public:
  SimWorld(DotTarget target, Rigid3d static_ref_from_target,
           std::optional<tracking::Trajectory> trajectory)
      : target_(std::move(target)),
        static_(static_ref_from_target),
        trajectory_(std::move(trajectory)) {
    restart();
    opened_unix_s_ = origin();
  }

  /// Static check targets in the room (the session's "checks"), rendered with the target.
  void add_fixed(const Rigid3d& ref_from_target) { fixed_.push_back(ref_from_target); }
  const std::vector<Rigid3d>& fixed() const { return fixed_; }

  /// The rig's drift, evaluated at the simulated time since the session opened (or as set).
  void set_drift(std::optional<sim::DriftModel> drift) { drift_ = std::move(drift); }
  const std::optional<sim::DriftModel>& drift() const { return drift_; }
  void set_drift_time(std::optional<double> t_s) {
    std::lock_guard<std::mutex> lock(mutex_);
    drift_time_s_ = t_s;
  }
  double drift_time_at(double unix_s) const {
    std::lock_guard<std::mutex> lock(mutex_);
    return drift_time_s_ ? *drift_time_s_ : unix_s - opened_unix_s_;
  }

  /// Time 0 of the trajectory is now.
  void restart() {
    std::lock_guard<std::mutex> lock(mutex_);
    origin_unix_s_ = now_unix_s();
  }

  /// The target's pose at Unix time t, or nullopt while it is hidden.
  std::optional<Rigid3d> ref_from_target_at(double unix_s) const {
    if (!trajectory_) return static_;
    const double t = unix_s - origin();
    if (trajectory_->occluded(t)) return std::nullopt;
    return trajectory_->ref_from_target(t, target_.centre_in_target());
  }

  /// The reference point in R at Unix time t [m] (also while hidden).
  Eigen::Vector3d truth_at(double unix_s) const {
    if (!trajectory_) return static_ * target_.reference_point_in_target;
    return trajectory_->ref_from_target(unix_s - origin(), target_.centre_in_target()) *
           target_.reference_point_in_target;
  }

  const DotTarget& target() const { return target_; }

 private:
  double origin() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return origin_unix_s_;
  }

  DotTarget target_;
  Rigid3d static_;
  std::optional<tracking::Trajectory> trajectory_;
  mutable std::mutex mutex_;
  double origin_unix_s_ = 0;
  double opened_unix_s_ = 0;
  std::vector<Rigid3d> fixed_;
  std::optional<sim::DriftModel> drift_;
  std::optional<double> drift_time_s_;
};

/// Everything a RigInstrument is made of.
struct RigParts {
  std::unique_ptr<HaltableStage> stage;
  std::unique_ptr<drivers::CameraSource> camera;
  camera::Intrinsicsd intrinsics;
  unsigned width_px = 0, height_px = 0;
  Calibration calibration;
  DotTarget target;
  FrameMeasureOptions measure;  ///< the session's point σ limit ("max_point_sigma_mm")
  tracking::LiveTrackerOptions tracking;
  std::string description;
  std::shared_ptr<SimWorld> world;  ///< simulations only: the truth
};

class RigInstrument final : public Instrument {
 public:
  RigInstrument(RigParts parts, const SessionConfig& config) : p_(std::move(parts)) {
    const auto apply = [&](drivers::Axis axis, const std::optional<ReadingInterval>& l) {
      if (!l) return;
      const ReadingInterval hw = p_.stage->hardware_limits(axis);
      if (l->min_rad < hw.min_rad || l->max_rad > hw.max_rad) {
        std::ostringstream msg;
        msg << std::string(drivers::axis_name(axis)) << " limits [" << l->min_rad * 180 / M_PI
            << ", " << l->max_rad * 180 / M_PI << "] deg exceed the stage's hardware limits ["
            << hw.min_rad * 180 / M_PI << ", " << hw.max_rad * 180 / M_PI << "] deg";
        throw FormatError(config.path, "stage_limits_deg", msg.str());
      }
      p_.stage->set_user_limits(axis, *l);
    };
    apply(drivers::Axis::kPan, config.pan_limits_rad);
    apply(drivers::Axis::kTilt, config.tilt_limits_rad);
  }

  ~RigInstrument() override {
    try {
      if (tracker_) tracker_->stop();
    } catch (...) {
      // Closing cannot report; the tracker has stopped the stage.
    }
  }

  MeasuredPoint measure_point() override {
    // The readings at the middle of the exposure: the source's own, or the stage's read before and
    // after the grab, interpolated at the frame's stamp. A frame exposed before the first reading
    // (queued by a free-running camera) is passed over.
    const drivers::AngleReading before = p_.stage->angles(drivers::deadline_in(kQueryTimeout));
    std::optional<drivers::CameraFrame> frame;
    std::optional<drivers::AngleReading> at_exposure;
    constexpr int kTries = 10;
    for (int k = 0; k < kTries && !at_exposure; ++k) {
      frame = p_.camera->grab(drivers::deadline_in(kQueryTimeout));
      if (!frame) throw DeviceError("the camera source has no more frames");
      at_exposure =
          frame->angles
              ? frame->angles
              : drivers::reading_at_exposure(
                    before, p_.stage->angles(drivers::deadline_in(kQueryTimeout)), frame->stamp);
    }
    if (!at_exposure) {
      throw DeviceError(std::to_string(kTries) +
                        " frames in a row were stamped before the stage reading that preceded "
                        "them: the camera's stamps lag (" +
                        p_.camera->describe() + ")");
    }
    camera::check_image_size(camera::Camera{"camera", p_.intrinsics, p_.width_px, p_.height_px},
                             frame->image.getWidth(), frame->image.getHeight(), "camera frame");
    const drivers::AngleReading reading = *at_exposure;
    const FrameObservation seen = observe_frame(
        [&] { return vision::detect_dot_target(frame->image, p_.intrinsics, p_.target); });
    // The Instrument contract: a frame that cannot be measured is an exception (the vision's own).
    if (seen.cause()) std::rethrow_exception(seen.cause());
    const MeasuredPoint m = measure_frame(
        p_.calibration, static_cast<std::int64_t>(frame->index),
        StampedReadings::at(drivers::unix_seconds(frame->stamp), reading.pan_rad, reading.tilt_rad),
        seen, p_.target.reference_point_in_target, p_.measure);
    if (m.status == MeasureStatus::kBadInput) throw InvalidArgument(m.message);
    if (!m.ok()) throw Error(m.message);
    return m;
  }

  void aim(const Eigen::Vector3d& p_in_ref) override {
    const TwoAxisModel& model = p_.calibration.model;
    const drivers::AngleReading now = p_.stage->angles(drivers::deadline_in(kQueryTimeout));
    const auto solution =
        model.aim(p_in_ref, Eigen::Vector3d::UnitZ(), model.encoder1.true_from_reading(now.pan_rad),
                  model.encoder2.true_from_reading(now.tilt_rad), true_limits());
    if (!solution) {
      std::ostringstream msg;
      msg << "aim: no solution within the stage limits for the point (" << p_in_ref.x() * 1e3
          << ", " << p_in_ref.y() * 1e3 << ", " << p_in_ref.z() * 1e3 << ") mm";
      throw OutOfReachError(msg.str());
    }
    // Until it arrives (or if halted on the way) the aim point follows the stage's angles.
    aim_point_.reset();
    try {
      p_.stage->move_to(model.encoder1.reading_from_true(solution->pan_rad),
                        model.encoder2.reading_from_true(solution->tilt_rad),
                        drivers::deadline_in(kMoveTimeout));
    } catch (const InvalidArgument& e) {
      throw OutOfReachError(std::string("aim: ") + e.what());
    }
    aim_point_ = p_in_ref;
  }

  Eigen::Vector3d aim_point() const override {
    if (aim_point_) return *aim_point_;
    // After start, home or tracking: the point 2 m along the optical axis at the current angles
    // (while tracking, the tracker's newest reading: the stage belongs to its thread).
    const drivers::AngleReading now = tracker_
                                          ? tracker_->stats().last_reading
                                          : p_.stage->angles(drivers::deadline_in(kQueryTimeout));
    return p_.calibration.model.ref_from_cam_readings(now.pan_rad, now.tilt_rad) *
           Eigen::Vector3d(0, 0, 2.0);
  }

  void home() override {
    aim_point_.reset();
    p_.stage->home(drivers::deadline_in(kMoveTimeout));
    homed_ = true;
  }

  // From any thread: the HaltableStage serialises it with the call in progress. A tracking run
  // ends at its next velocity command (refused while held), halting the stage itself.
  void halt() override { p_.stage->halt_and_hold(drivers::deadline_in(kQueryTimeout)); }

  void release_halt() override { p_.stage->release(); }

  InstrumentStatus status() const override {
    // While tracking, the stage belongs to the tracking thread: report its newest reading. A
    // stage that no longer answers (a run ended by a device error) gives the last reading known,
    // and the description says why.
    InstrumentStatus s;
    s.description = p_.description;
    drivers::AngleReading now = last_stats_.last_reading;
    if (tracker_) {
      now = tracker_->stats().last_reading;
    } else {
      try {
        now = p_.stage->angles(drivers::deadline_in(kQueryTimeout));
      } catch (const Error& e) {
        if (last_stats_.error.empty()) throw;
        s.description += " (stage unreachable: " + std::string(e.what()) + ")";
      }
    }
    s.homed = homed_;
    s.pan_rad = now.pan_rad;
    s.tilt_rad = now.tilt_rad;
    s.tracking = tracker_ && tracker_->running();
    const tracking::LiveStats t = tracker_ ? tracker_->stats() : last_stats_;
    s.track.frames = t.frames;
    s.track.measured = t.measured;
    s.track.lock_lost_frames = t.lock_lost_frames;
    s.track.reacquisitions = t.reacquisitions;
    s.track.max_pixel_error_px = t.max_pixel_error_px;
    s.track.camera_lost_frames = t.camera_lost_frames;
    s.track.camera_skipped_frames = t.camera_skipped_frames;
    s.track.loop_s_total = t.loop_s_total;
    s.track.elapsed_s = t.elapsed_s;
    s.track.state = t.frames > 0 ? servo::to_string(t.state) : "";
    s.track.error = t.error;
    return s;
  }

  void track_start(PointCallback on_point) override {
    if (tracker_) throw InvalidArgument("track_start: already tracking");
    if (p_.stage->held()) {
      throw HaltedError("track_start: the stage is halted (release the halt first)");
    }
    if (p_.world) p_.world->restart();
    tracking::LiveTrackerOptions options = p_.tracking;
    options.width_px = p_.width_px;
    options.height_px = p_.height_px;
    auto tracker = std::make_unique<tracking::LiveTracker>(*p_.stage, *p_.camera, p_.intrinsics,
                                                           p_.calibration, p_.target, options);
    tracker->start(std::move(on_point));
    tracker_ = std::move(tracker);
    aim_point_.reset();
  }

  void track_stop() override {
    if (!tracker_) throw InvalidArgument("track_stop: not tracking");
    std::unique_ptr<tracking::LiveTracker> tracker = std::move(tracker_);
    try {
      tracker->stop();  // rethrows the device error that ended the run, if any
    } catch (...) {
      last_stats_ = tracker->stats();
      throw;
    }
    last_stats_ = tracker->stats();
  }

  const SimWorld* world() const { return p_.world.get(); }
  SimWorld* mutable_world() { return p_.world.get(); }

 private:
  // The stage's limits are on readings; aiming works in true angles.
  TrueAngleLimits true_limits() const {
    const TwoAxisModel& m = p_.calibration.model;
    return omni::true_limits(tracking::limits_of(*p_.stage), m.encoder1, m.encoder2);
  }

  RigParts p_;
  std::unique_ptr<tracking::LiveTracker> tracker_;
  tracking::LiveStats last_stats_;
  std::optional<Eigen::Vector3d> aim_point_;
  bool homed_ = false;
};

Calibration read_session_calibration(const SessionConfig& config) {
  try {
    return read_calibration(config.calibration_file);
  } catch (const CalibrationError&) {
    throw;
  } catch (const Error& e) {
    // Nested, so that a face can still tell bad input (a FormatError) from a failure.
    std::throw_with_nested(
        CalibrationError(std::string("cannot use the calibration: ") + e.what()));
  }
}

/// The simulated camera of `rig` on `stage`; `sim_stage` is the in-process SimStage, or null when
/// the stage is a device (then the image is rendered at the readings' true angles).
std::unique_ptr<drivers::CameraSource> sim_camera(const sim::Rig& rig, drivers::Stage& stage,
                                                  drivers::SimStage* sim_stage,
                                                  std::shared_ptr<SimWorld> world) {
  auto frame_counter = std::make_shared<std::uint64_t>(0);
  auto render = [rig, sim_stage, world, frame_counter](const drivers::AngleReading& r,
                                                       vpImage<unsigned char>& image) {
    const double stamp_unix = drivers::unix_seconds(r.stamp);
    Rigid3d ref_from_cam;
    if (world->drift()) {
      // A drifting rig: the true angles through the drifted axes and camera offset.
      const drivers::AngleReading t =
          sim_stage
              ? sim_stage->true_angles()
              : drivers::AngleReading{rig.stage.encoder1.true_from_reading(r.pan_rad),
                                      rig.stage.encoder2.true_from_reading(r.tilt_rad), r.stamp};
      ref_from_cam = world->drift()->ref_from_cam(rig.stage, t.pan_rad, t.tilt_rad,
                                                  world->drift_time_at(stamp_unix));
    } else {
      ref_from_cam = sim_stage
                         ? sim_stage->ref_from_cam_true()
                         : rig.stage.ref_from_cam(rig.stage.encoder1.true_from_reading(r.pan_rad),
                                                  rig.stage.encoder2.true_from_reading(r.tilt_rad));
    }
    std::vector<sim::PlanarObject> objects;
    const auto add = [&](const Rigid3d& ref_from_target) {
      const Rigid3d cam_from_target = ref_from_cam.inverse() * ref_from_target;
      if (cam_from_target.translation().z() > 0) objects.push_back({cam_from_target, rig.target});
    };
    if (const auto ref_from_target = world->ref_from_target_at(stamp_unix)) add(*ref_from_target);
    for (const Rigid3d& f : world->fixed()) add(f);
    image = sim::render(rig.main.intrinsics, rig.main.width_px, rig.main.height_px, objects,
                        rig.formation, rig.seed * 1000003ULL + (*frame_counter)++);
  };
  return std::make_unique<drivers::SimCameraSource>(stage, render, rig.main.width_px,
                                                    rig.main.height_px);
}

tracking::LiveTrackerOptions tracking_options(const SessionConfig& config, bool simulated) {
  tracking::LiveTrackerOptions o;
  o.frame_rate_hz = config.tracking.frame_rate_hz > 0 ? config.tracking.frame_rate_hz
                                                      : (simulated ? kSimFrameRateHz : 0.0);
  o.tracking.angles.time_offset_s = config.tracking.time_offset_s;
  o.time_sigma_s = config.tracking.time_sigma_s;
  if (config.tracking.goal_px) {
    o.goal_at_principal_point = false;
    o.tracking.goal_px = *config.tracking.goal_px;
  }
  // At 15 frames/s a reading per frame is 67 ms apart: allow the loop to extrapolate that far.
  o.tracking.angles.max_extrapolation_s = 0.1;
  return o;
}

/// The rig's static targets a simulated session's checks measure: the names of checks.nominal_mm
/// and of the check targets file (if it exists). Each must be a static target of the rig.
std::vector<std::string> simulated_check_targets(const SessionConfig& config, const sim::Rig& rig) {
  std::vector<std::string> names;
  if (!config.checks) return names;
  const auto need = [&](const std::string& n, const std::string& file, const std::string& field) {
    for (const sim::StaticTarget& t : rig.static_targets) {
      if (t.name == n) {
        names.push_back(n);
        return;
      }
    }
    throw FormatError(file, field,
                      "check target \"" + n + "\" is not a static target of the simulated rig " +
                          config.rig_file + " (a simulated check measures the rig's targets)");
  };
  for (const auto& [n, p] : config.checks->nominal_in_ref_m) {
    (void)p;
    need(n, config.path, "checks.nominal_mm." + n);
  }
  if (std::filesystem::exists(config.checks->targets_file)) {
    for (const check::CheckTarget& t :
         check::load_check_targets(config.checks->targets_file).targets) {
      if (std::find(names.begin(), names.end(), t.name) == names.end()) {
        need(t.name, config.checks->targets_file, "targets");
      }
    }
  }
  return names;
}

std::unique_ptr<Instrument> make_simulated(const SessionConfig& config) {
  if (config.rig_file.empty()) {
    throw FormatError(config.path, "rig", "the simulated camera needs a rig file");
  }
  sim::Rig rig = sim::load_rig(config.rig_file);
  RigParts parts;
  parts.calibration = read_session_calibration(config);
  parts.measure.max_sigma_m = config.max_point_sigma_m;
  parts.target = config.target_file.empty() ? rig.target : vision::load_target(config.target_file);
  std::optional<tracking::Trajectory> trajectory;
  if (!config.sim_trajectory_file.empty()) {
    trajectory = tracking::Trajectory::load(config.sim_trajectory_file);
  }
  const std::string name = config.sim_target.empty() ? rig.link_target : config.sim_target;
  if (std::none_of(rig.static_targets.begin(), rig.static_targets.end(),
                   [&](const sim::StaticTarget& t) { return t.name == name; })) {
    std::string known;
    for (const sim::StaticTarget& t : rig.static_targets)
      known += (known.empty() ? "" : ", ") + t.name;
    throw FormatError(config.path, "sim_target",
                      "no static target named \"" + name + "\" in the rig " + config.rig_file +
                          " (it has: " + known + ")");
  }
  parts.world = std::make_shared<SimWorld>(rig.target, rig.static_target(name).ref_from_target,
                                           std::move(trajectory));
  parts.world->set_drift(rig.drift);
  for (const std::string& check_name : simulated_check_targets(config, rig)) {
    if (check_name != name) parts.world->add_fixed(rig.static_target(check_name).ref_from_target);
  }
  drivers::SimStage* sim_stage = nullptr;
  if (config.stage == "sim:") {
    drivers::SimStageOptions options = drivers::sim_options_from_rig(config.rig_file);
    auto stage = std::make_unique<drivers::SimStage>(options);
    sim_stage = stage.get();
    parts.stage = std::make_unique<HaltableStage>(std::move(stage));
  } else {
    parts.stage = std::make_unique<HaltableStage>(drivers::open_stage(config.stage));
  }
  parts.camera = sim_camera(rig, *parts.stage, sim_stage, parts.world);
  parts.intrinsics = rig.main.intrinsics;
  parts.width_px = rig.main.width_px;
  parts.height_px = rig.main.height_px;
  parts.tracking = tracking_options(config, true);
  parts.description = "simulated rig " + rig.name + " (" + parts.stage->describe() +
                      ", rendered camera" +
                      (config.sim_trajectory_file.empty() ? "" : ", moving target") + ")";
  return std::make_unique<RigInstrument>(std::move(parts), config);
}

}  // namespace

std::unique_ptr<Instrument> make_rig_instrument(const SessionConfig& config) {
  if (config.camera == "sim") return make_simulated(config);
  if (!config.sim_trajectory_file.empty() || !config.sim_target.empty()) {
    throw FormatError(config.path, config.sim_target.empty() ? "sim_trajectory" : "sim_target",
                      "only a simulated camera (\"camera\": \"sim\") has a simulated target");
  }
  const std::string v4l2 = "v4l2:";
  const bool genicam = drivers::is_genicam_uri(config.camera);
  if (config.camera.rfind(v4l2, 0) != 0 && !genicam) {
    throw NotAvailableError(config.path + ": camera source \"" + config.camera +
                            "\" cannot drive a live instrument (use \"sim\", \"genicam://ID\" "
                            "or \"v4l2:/dev/videoN\"; a recorded sequence is measured with "
                            "`omnimeter measure`)");
  }
  if (config.camera_model_file.empty()) {
    throw FormatError(config.path, "camera_model",
                      "a live camera needs its intrinsics (a ViSP camera XML file)");
  }
  if (config.stage == "sim:") {
    throw FormatError(config.path, "stage",
                      "a live camera cannot see the simulated stage; name the real stage's URI");
  }
  const camera::Camera camera_model = vision::load_camera_xml(config.camera_model_file);
  RigParts parts;
  parts.calibration = read_session_calibration(config);
  parts.measure.max_sigma_m = config.max_point_sigma_m;
  parts.target = vision::load_target(config.target_file);
  if (genicam) {
    drivers::GenicamSettings settings;
    try {
      settings = drivers::parse_genicam_uri(config.camera);
    } catch (const InvalidArgument& e) {
      throw FormatError(config.path, "camera", e.what());
    }
    parts.camera = std::make_unique<drivers::GenicamCameraSource>(
        settings, drivers::deadline_in(std::chrono::seconds(10)));
  } else {
    parts.camera = std::make_unique<drivers::V4l2CameraSource>(config.camera.substr(v4l2.size()));
  }
  parts.stage = std::make_unique<HaltableStage>(drivers::open_stage(config.stage));
  parts.intrinsics = camera_model.intrinsics;
  parts.width_px = camera_model.width;
  parts.height_px = camera_model.height;
  parts.tracking = tracking_options(config, false);
  parts.description = "rig (" + parts.stage->describe() + ", " + parts.camera->describe() + ")";
  return std::make_unique<RigInstrument>(std::move(parts), config);
}

void rig_set_drift_time(Instrument& instrument, std::optional<double> t_s) {
  auto* rig = dynamic_cast<RigInstrument*>(&instrument);
  if (!rig || !rig->world()) {
    throw InvalidArgument("drift time: not a simulated rig instrument");
  }
  if (!rig->world()->drift()) {
    throw InvalidArgument("drift time: the simulated rig has no \"drift\" block");
  }
  rig->mutable_world()->set_drift_time(t_s);
}

Eigen::Vector3d rig_truth_in_ref(const Instrument& instrument) {
  return rig_truth_at(instrument, now_unix_s());
}

Eigen::Vector3d rig_truth_at(const Instrument& instrument, double unix_time_s) {
  const auto* rig = dynamic_cast<const RigInstrument*>(&instrument);
  if (!rig || !rig->world()) {
    throw InvalidArgument("rig truth: not a simulated rig instrument");
  }
  return rig->world()->truth_at(unix_time_s);
}

}  // namespace omni
