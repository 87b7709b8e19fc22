// A measuring session: an Instrument opened from a configuration file, with its output frame and a
// mutex. This is the C++ API the C ABI (plugin/capi) and the I++ DME server (plugin/ippdme) adapt.
//
// Frames: points given to and returned by Session are in the session's output frame F
// (SessionConfig::frame_name; "ref" means R itself): p_in_frame = frame_from_ref · p_in_ref, and
// covariances are rotated alike (Σ_F = R·Σ_R·Rᵀ). Units: metres, radians.
// Thread safety: every call locks one mutex, so calls from any thread are serialised; tracking
// callbacks run on the tracking thread without that lock.
#pragma once

#include <memory>
#include <mutex>
#include <string>

#include "plugin/session/instrument.hpp"
#include "plugin/session/measured_point.hpp"
#include "plugin/session/session_config.hpp"

namespace omni {

class Session {
 public:
  Session(SessionConfig config, std::unique_ptr<Instrument> instrument);
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  const SessionConfig& config() const { return config_; }
  const std::string& frame_name() const { return config_.frame_name; }

  using FramedCallback = std::function<void(const FramedPoint&)>;

  FramedPoint measure_point();
  /// Aims at a point given in the output frame [m].
  void aim(const Eigen::Vector3d& p_in_frame);
  FramedPoint measure_at(const Eigen::Vector3d& nominal_in_frame);
  /// Current aim point in the output frame [m].
  Eigen::Vector3d aim_point() const;
  void home();
  InstrumentStatus status() const;
  void track_start(FramedCallback on_point);
  void track_stop();

  /// The instrument itself, for tests (e.g. a FakeInstrument's truth). Not locked.
  Instrument& instrument() { return *instrument_; }

 private:
  FramedPoint to_frame(const MeasuredPoint& p_ref) const;

  SessionConfig config_;
  std::unique_ptr<Instrument> instrument_;
  mutable std::mutex mutex_;
  bool tracking_ = false;
};

/// Opens the session a configuration file describes. Throws FormatError (config, target),
/// CalibrationError (calibration missing, unreadable or of another format), NotAvailableError
/// (an instrument whose parts are not in this build), DeviceError/TimeoutError (devices).
std::unique_ptr<Session> open_session(const std::string& config_path);

/// Builds the configured instrument ("rig" or "fake"). Exposed for tests.
std::unique_ptr<Instrument> make_instrument(const SessionConfig& config);

/// The real instrument: stage + camera + vision + measurement (rig_instrument.cpp).
std::unique_ptr<Instrument> make_rig_instrument(const SessionConfig& config);

}  // namespace omni
