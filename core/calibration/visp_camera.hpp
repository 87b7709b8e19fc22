// Conversions between PinholeKud and ViSP's vpCameraParameters, and ViSP's XML camera files.
#pragma once

#include <string>

#include "core/calibration/projection.hpp"

class vpCameraParameters;

namespace omni {

/// ViSP camera with distortion (perspectiveProjWithDistortion) from our intrinsics.
vpCameraParameters to_visp(const PinholeKud& cam);
/// Our intrinsics from a ViSP camera; a camera without distortion gives kud = kdu = 0.
PinholeKud from_visp(const vpCameraParameters& cam);

/// Writes `cam` as camera `name` of image size `width`×`height` to ViSP's XML format at `path`
/// (atomically). Throws omni::Error naming the path on failure.
void write_visp_xml(const std::string& path, const std::string& name, const PinholeKud& cam,
                    unsigned width, unsigned height);
/// Reads camera `name` (perspective with distortion) from a ViSP XML file. Throws FormatError
/// naming the file if the camera is absent or the file unreadable.
PinholeKud read_visp_xml(const std::string& path, const std::string& name, unsigned width = 0,
                         unsigned height = 0);

}  // namespace omni
