// The real instrument: a stage, a camera source, the vision (detect + pose with covariance) and
// the measurement (p_R = M1·M2·T_CW·q_W with Σ_p; MATH.md "Measured point").
//
// Camera source "sim": the simulated reference rig (core/sim). The stage is then the in-process
// simulated stage (drivers' SimStage) built from the rig's TRUE kinematics, because the simulated
// camera renders what the camera sees at the stage's true pose; the measuring target is the rig's
// static target `sim_target` (default: the rig's link target, in view at zero angles). Images are
// rendered, detected and measured exactly as a real camera's would be; only the calibration comes
// from the session's calibration file. Other camera sources are not in this build yet: they answer
// NotAvailableError naming what is missing.
#include <chrono>
#include <cmath>
#include <sstream>

#include "core/calibration/calibration_file.hpp"
#include "core/measure/point_measurement.hpp"
#include "core/sim/render.hpp"
#include "core/sim/rig.hpp"
#include "core/vision/dot_detector.hpp"
#include "core/vision/target_file.hpp"
#include "drivers/sim/sim_stage.hpp"
#include "plugin/session/rig_instrument.hpp"
#include "plugin/session/session.hpp"

namespace omni {
namespace {

constexpr auto kMoveTimeout = std::chrono::seconds(30);
constexpr auto kQueryTimeout = std::chrono::seconds(2);
constexpr double kRadToDeg = 180.0 / M_PI;

double now_unix_s() {
  using namespace std::chrono;
  return duration<double>(system_clock::now().time_since_epoch()).count();
}

class SimRigInstrument final : public Instrument {
 public:
  SimRigInstrument(sim::Rig rig, Calibration cal, DotTarget target, Rigid3d ref_from_target)
      : rig_(std::move(rig)),
        cal_(std::move(cal)),
        target_(std::move(target)),
        ref_from_target_(ref_from_target) {
    drivers::SimStageOptions options = drivers::SimStageOptions{}.with_model(rig_.stage);
    options.seed = rig_.seed;
    options.pan.noise_sigma_rad = rig_.pan_noise.sigma_rad;
    options.tilt.noise_sigma_rad = rig_.tilt_noise.sigma_rad;
    stage_ = std::make_unique<drivers::SimStage>(options);
  }

  MeasuredPoint measure_point() override {
    const drivers::AngleReading reading = stage_->angles(drivers::deadline_in(kQueryTimeout));
    const Rigid3d cam_from_target = stage_->ref_from_cam_true().inverse() * ref_from_target_;
    if (cam_from_target.translation().z() <= 0) {
      throw NotVisibleError("target not in view: it is behind the camera");
    }
    const std::int64_t frame = next_frame_++;
    const vpImage<unsigned char> image =
        sim::render(rig_.main.intrinsics, rig_.main.width_px, rig_.main.height_px,
                    {sim::PlanarObject{cam_from_target, target_}}, rig_.formation,
                    rig_.seed * 1000003ULL + static_cast<std::uint64_t>(frame));
    const vision::TargetObservation obs =
        vision::detect_dot_target(image, rig_.main.intrinsics, target_);
    MeasuredPoint p =
        omni::measure_point(cal_, reading.pan_rad, reading.tilt_rad, obs.cam_from_target,
                            obs.pose_covariance, target_.reference_point_in_target);
    p.time_s = now_unix_s();
    p.frame_id = frame;
    p.reprojection_rms_px = obs.reprojection_rms_px;
    p.dots_used = obs.dots_used;
    return p;
  }

  void aim(const Eigen::Vector3d& p_in_ref) override {
    const drivers::AngleReading now = stage_->angles(drivers::deadline_in(kQueryTimeout));
    const double pan_true = cal_.model.encoder1.true_from_reading(now.pan_rad);
    const double tilt_true = cal_.model.encoder2.true_from_reading(now.tilt_rad);
    const auto solution =
        cal_.model.aim(p_in_ref, Eigen::Vector3d::UnitZ(), pan_true, tilt_true, rig_.limits);
    if (!solution) {
      std::ostringstream msg;
      msg << "aim: no solution within the stage limits for the point (" << p_in_ref.x() * 1e3
          << ", " << p_in_ref.y() * 1e3 << ", " << p_in_ref.z() * 1e3 << ") mm";
      throw OutOfReachError(msg.str());
    }
    const double pan_reading = cal_.model.encoder1.reading_from_true(solution->pan_rad);
    const double tilt_reading = cal_.model.encoder2.reading_from_true(solution->tilt_rad);
    try {
      stage_->move_to(pan_reading, tilt_reading, drivers::deadline_in(kMoveTimeout));
    } catch (const InvalidArgument& e) {
      throw OutOfReachError(std::string("aim: ") + e.what());
    }
    aim_point_ = p_in_ref;
  }

  Eigen::Vector3d aim_point() const override {
    if (aim_point_) return *aim_point_;
    // After start or home: the point 2 m along the optical axis at the current angles.
    const drivers::AngleReading now = stage_->angles(drivers::deadline_in(kQueryTimeout));
    return cal_.model.ref_from_cam_readings(now.pan_rad, now.tilt_rad) * Eigen::Vector3d(0, 0, 2.0);
  }

  void home() override {
    stage_->home(drivers::deadline_in(kMoveTimeout));
    homed_ = true;
    aim_point_.reset();
  }

  InstrumentStatus status() const override {
    const drivers::AngleReading now = stage_->angles(drivers::deadline_in(kQueryTimeout));
    InstrumentStatus s;
    s.homed = homed_;
    s.pan_rad = now.pan_rad;
    s.tilt_rad = now.tilt_rad;
    s.description = "simulated rig " + rig_.name + " (" + stage_->describe() + ", rendered camera)";
    return s;
  }

  /// Truth for tests: the target's reference point in R [m].
  Eigen::Vector3d truth_in_ref() const {
    return ref_from_target_ * target_.reference_point_in_target;
  }

 private:
  sim::Rig rig_;
  Calibration cal_;
  DotTarget target_;
  Rigid3d ref_from_target_;
  std::unique_ptr<drivers::SimStage> stage_;
  std::optional<Eigen::Vector3d> aim_point_;
  std::int64_t next_frame_ = 0;
  bool homed_ = false;
};

}  // namespace

std::unique_ptr<Instrument> make_rig_instrument(const SessionConfig& config) {
  if (config.camera != "sim") {
    throw NotAvailableError(config.path + ": camera source \"" + config.camera +
                            "\" is not available in this build (only \"sim\"): a recorded-"
                            "sequence or V4L2 camera source for the live instrument is missing");
  }
  if (config.stage != "sim:") {
    throw NotAvailableError(config.path +
                            ": the simulated camera needs the in-process simulated "
                            "stage (\"stage\": \"sim:\"), got \"" +
                            config.stage + "\"");
  }
  if (config.rig_file.empty()) {
    throw FormatError(config.path, "rig", "the simulated camera needs a rig file");
  }
  sim::Rig rig = sim::load_rig(config.rig_file);
  Calibration cal;
  try {
    cal = read_calibration(config.calibration_file);
  } catch (const CalibrationError&) {
    throw;
  } catch (const Error& e) {
    throw CalibrationError(std::string("cannot use the calibration: ") + e.what());
  }
  DotTarget target =
      config.target_file.empty() ? rig.target : vision::load_target(config.target_file);
  const std::string name = config.sim_target.empty() ? rig.link_target : config.sim_target;
  const Rigid3d ref_from_target = rig.static_target(name).ref_from_target;
  return std::make_unique<SimRigInstrument>(std::move(rig), std::move(cal), std::move(target),
                                            ref_from_target);
}

Eigen::Vector3d rig_truth_in_ref(const Instrument& instrument) {
  const auto* rig = dynamic_cast<const SimRigInstrument*>(&instrument);
  if (!rig) throw InvalidArgument("rig_truth_in_ref: not a simulated rig instrument");
  return rig->truth_in_ref();
}

}  // namespace omni
