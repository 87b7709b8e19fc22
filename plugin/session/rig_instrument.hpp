// The real instrument (rig_instrument.cpp): stage + camera source + vision + measurement.
#pragma once

#include <Eigen/Core>

#include "plugin/session/instrument.hpp"

namespace omni {

/// The truth of a simulated rig instrument: its target's reference point in R [m], for tests.
/// InvalidArgument for any other instrument.
Eigen::Vector3d rig_truth_in_ref(const Instrument& instrument);

}  // namespace omni
