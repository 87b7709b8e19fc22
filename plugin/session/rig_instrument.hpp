// The real instrument (rig_instrument.cpp): stage + camera source + vision + measurement, and
// tracking on the same devices (plugin/tracking's LiveTracker).
#pragma once

#include <Eigen/Core>

#include "plugin/session/instrument.hpp"

namespace omni {

/// The truth of a simulated rig instrument: its target's reference point in R [m] now, or at a
/// Unix time (a target moving along the session's sim_trajectory; its time 0 is the last
/// track_start, or the session's opening). InvalidArgument for any other instrument.
Eigen::Vector3d rig_truth_in_ref(const Instrument& instrument);
Eigen::Vector3d rig_truth_at(const Instrument& instrument, double unix_time_s);

}  // namespace omni
