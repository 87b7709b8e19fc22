// The camera model: ViSP's vpCameraParameters (pinhole + one radial distortion term) and the image
// size it was calibrated for. docs/vision.md ("Camera model").
//
// ViSP's model (metres → pixels, with distortion): u = u0 + px·x·(1 + kud·r²), v = v0 + py·y·(1 +
// kud·r²), r² = x² + y², (x, y) = (X/Z, Y/Z) in the camera frame. `kdu` is its separately fitted
// inverse (pixels → metres), x ≈ (u − u0)/px · (1 + kdu·r_d²). This project treats `kud` as the
// truth (rendering, pose residuals) and uses `kdu` only as ViSP does (vpPixelMeterConversion).
// OpenCV's model with k1 = kud and k2 = p1 = p2 = k3 = 0 is the same forward map.
#pragma once

#include <visp3/core/vpCameraParameters.h>

#include <string>

namespace omni::vision {

struct CameraModel {
  std::string name = "camera";
  vpCameraParameters params;
  unsigned width = 0;   ///< image width the calibration holds for [px]
  unsigned height = 0;  ///< image height [px]
};

/// Reads camera `camera_name` (empty: the first camera) with distortion from a ViSP camera XML
/// file (vpXmlParserCamera). Throws FormatError(path, field, ...) when the file is missing, not
/// ViSP XML, has no such camera, or lacks image_width/image_height.
CameraModel load_camera_xml(const std::string& path, const std::string& camera_name = "");

/// Writes `camera` to `path` in ViSP's camera XML, atomically, with every value printed at 17
/// significant digits so that load_camera_xml(save_camera_xml(c)) == c exactly. Existing other
/// cameras in the file are not kept (one camera per file).
void save_camera_xml(const std::string& path, const CameraModel& camera);

/// Imports an OpenCV calibration (cv::FileStorage YAML/XML: camera_matrix, distortion_coefficients,
/// image_width, image_height). k1 becomes kud; kdu is fitted as its least-squares inverse over the
/// image (fit_kdu). Throws FormatError naming the file and field if a key is missing or if the file
/// uses terms ViSP's model cannot hold (k2, p1, p2, k3 ≠ 0, or fx/fy skew).
CameraModel import_opencv_yaml(const std::string& path);

/// Least-squares kdu for a given kud over the image's field of view: minimises, over radii up to
/// the farthest image corner, Σ (r_u − r_d·(1 + kdu·r_d²))² with r_u the exact inverse of
/// r_d = r_u·(1 + kud·r_u²).
double fit_kdu(double kud, double px, double py, double u0, double v0, unsigned width,
               unsigned height);

/// Throws FormatError(image_name, "size", ...) if the image size differs from the camera's.
void check_image_size(const CameraModel& camera, unsigned image_width, unsigned image_height,
                      const std::string& image_name);

}  // namespace omni::vision
