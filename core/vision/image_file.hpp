// Reading grey images with typed errors (PGM/PPM, PNG, JPEG, anything OpenCV reads).
//
// A missing, empty, truncated or undecodable file is a FormatError naming the file and the cause;
// never a crash, never a partially read image handed on as if whole. Colour images are converted
// to grey (OpenCV's weights).
#pragma once

#include <visp3/core/vpImage.h>

#include <string>

#include "core/vision/camera_model.hpp"

namespace omni::vision {

/// Reads `path` as an 8-bit grey image. Checks before decoding: the file exists and is not empty;
/// a binary PGM/PPM holds all the bytes its header promises; a PNG ends with its IEND chunk; a
/// JPEG ends with its EOI marker. Throws FormatError(path, "", cause).
vpImage<unsigned char> read_grey_image(const std::string& path);

/// read_grey_image and check_image_size against `camera`.
vpImage<unsigned char> read_grey_image(const std::string& path, const CameraModel& camera);

}  // namespace omni::vision
