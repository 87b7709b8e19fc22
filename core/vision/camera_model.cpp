// Camera files: ViSP XML read/write, OpenCV import (see camera_model.hpp).
#include "core/vision/camera_model.hpp"

#include <visp3/core/vpException.h>
#include <visp3/core/vpXmlParserCamera.h>

#include <iostream>
#include <mutex>

#include <cmath>
#include <fstream>
#include <opencv2/core.hpp>
#include <sstream>

#include "core/common/error.hpp"
#include "core/io/atomic_file.hpp"

namespace omni::vision {
namespace {

std::string g17(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

bool file_exists(const std::string& path) { return std::ifstream(path).good(); }

}  // namespace

CameraModel load_camera_xml(const std::string& path, const std::string& camera_name) {
  if (!file_exists(path)) throw FormatError(path, "", "cannot open camera file");
  // ViSP's parser needs the camera's name: without one, take the file's first camera.
  std::string name = camera_name;
  if (name.empty()) {
    const std::string text = io::read_file(path);
    const size_t cam = text.find("<camera>");
    const size_t a = cam == std::string::npos ? cam : text.find("<name>", cam);
    const size_t b = a == std::string::npos ? a : text.find("</name>", a);
    if (b == std::string::npos)
      throw FormatError(path, "camera/name", "no named camera in the file");
    name = text.substr(a + 6, b - a - 6);
    const auto trim = name.find_first_not_of(" \t\r\n");
    name = trim == std::string::npos
               ? ""
               : name.substr(trim, name.find_last_not_of(" \t\r\n") - trim + 1);
  }
  CameraModel out;
  vpXmlParserCamera parser;
  int status = vpXmlParserCamera::SEQUENCE_ERROR;
  try {
    // ViSP's parser reports "Found camera with name ..." on std::cout; a library must not write
    // to the host's standard output, so the stream is muted for the call.
    static std::mutex cout_mutex;
    const std::lock_guard<std::mutex> lock(cout_mutex);
    std::ostringstream sink;
    std::streambuf* const saved = std::cout.rdbuf(sink.rdbuf());
    try {
      status =
          parser.parse(out.params, path, name, vpCameraParameters::perspectiveProjWithDistortion);
    } catch (...) {
      std::cout.rdbuf(saved);
      throw;
    }
    std::cout.rdbuf(saved);
  } catch (const vpException& e) {
    throw FormatError(path, "", std::string("not a ViSP camera XML file: ") + e.getMessage());
  }
  if (status != vpXmlParserCamera::SEQUENCE_OK)
    throw FormatError(path, "camera " + name,
                      "no camera with a perspective-with-distortion model found");
  out.name = parser.getCameraName();
  out.width = parser.getWidth();
  out.height = parser.getHeight();
  if (out.width == 0 || out.height == 0)
    throw FormatError(path, "image_width/image_height", "missing or zero image size");
  if (!(out.params.get_px() > 0 && out.params.get_py() > 0))
    throw FormatError(path, "px/py", "focal lengths must be positive");
  return out;
}

void save_camera_xml(const std::string& path, const CameraModel& c) {
  const auto& p = c.params;
  std::ostringstream x;
  x << "<?xml version=\"1.0\"?>\n<root>\n  <!--This file stores intrinsic camera parameters used\n"
       "   in the vpCameraParameters Class of ViSP available\n   at https://visp.inria.fr ."
       " Written by omnimeter.-->\n"
    << "  <camera>\n    <name>" << c.name << "</name>\n    <image_width>" << c.width
    << "</image_width>\n    <image_height>" << c.height << "</image_height>\n"
    << "    <model>\n      <type>perspectiveProjWithoutDistortion</type>\n"
    << "      <px>" << g17(p.get_px()) << "</px>\n      <py>" << g17(p.get_py())
    << "</py>\n      <u0>" << g17(p.get_u0()) << "</u0>\n      <v0>" << g17(p.get_v0())
    << "</v0>\n    </model>\n"
    << "    <model>\n      <type>perspectiveProjWithDistortion</type>\n"
    << "      <px>" << g17(p.get_px()) << "</px>\n      <py>" << g17(p.get_py())
    << "</py>\n      <u0>" << g17(p.get_u0()) << "</u0>\n      <v0>" << g17(p.get_v0())
    << "</v0>\n      <kud>" << g17(p.get_kud()) << "</kud>\n      <kdu>" << g17(p.get_kdu())
    << "</kdu>\n    </model>\n  </camera>\n</root>\n";
  io::write_file_atomic(path, x.str());
}

double fit_kdu(double kud, double px, double py, double u0, double v0, unsigned width,
               unsigned height) {
  // Farthest corner radius in distorted normalised units.
  double rmax = 0;
  for (double u : {0.0, static_cast<double>(width)})
    for (double v : {0.0, static_cast<double>(height)})
      rmax = std::max(rmax, std::hypot((u - u0) / px, (v - v0) / py));
  double num = 0, den = 0;
  const int n = 200;
  for (int i = 1; i <= n; ++i) {
    const double rd = rmax * i / n;
    double r = rd;
    for (int it = 0; it < 8; ++it) r -= (r + kud * r * r * r - rd) / (1 + 3 * kud * r * r);
    // Weight by circumference (uniform over the image disk).
    num += rd * rd * rd * (r - rd) * rd;
    den += rd * rd * rd * rd * rd * rd * rd;
  }
  return den > 0 ? num / den : 0.0;
}

CameraModel import_opencv_yaml(const std::string& path) {
  if (!file_exists(path)) throw FormatError(path, "", "cannot open calibration file");
  cv::FileStorage fs;
  try {
    if (!fs.open(path, cv::FileStorage::READ)) throw FormatError(path, "", "not an OpenCV file");
  } catch (const cv::Exception& e) {
    throw FormatError(path, "", std::string("not an OpenCV YAML/XML file: ") + e.what());
  }
  cv::Mat k, d;
  int w = 0, h = 0;
  try {
    fs["camera_matrix"] >> k;
    fs["distortion_coefficients"] >> d;
    fs["image_width"] >> w;
    fs["image_height"] >> h;
  } catch (const cv::Exception& e) {
    throw FormatError(path, "", std::string("unreadable: ") + e.what());
  }
  if (k.rows != 3 || k.cols != 3) throw FormatError(path, "camera_matrix", "missing or not 3x3");
  if (w <= 0 || h <= 0) throw FormatError(path, "image_width/image_height", "missing or zero");
  k.convertTo(k, CV_64F);
  if (std::abs(k.at<double>(0, 1)) > 1e-9)
    throw FormatError(path, "camera_matrix", "skew is not representable in ViSP's model");
  double k1 = 0;
  if (!d.empty()) {
    d.convertTo(d, CV_64F);
    const cv::Mat dd = d.reshape(1, 1);
    k1 = dd.at<double>(0, 0);
    for (int i = 1; i < dd.cols; ++i)
      if (std::abs(dd.at<double>(0, i)) > 1e-12)
        throw FormatError(path, "distortion_coefficients[" + std::to_string(i) + "]",
                          "ViSP's model has one radial term (k1); k2, p1, p2, k3... must be 0");
  }
  CameraModel out;
  out.name = "opencv";
  out.width = static_cast<unsigned>(w);
  out.height = static_cast<unsigned>(h);
  const double fx = k.at<double>(0, 0), fy = k.at<double>(1, 1);
  const double cx = k.at<double>(0, 2), cy = k.at<double>(1, 2);
  if (!(fx > 0 && fy > 0)) throw FormatError(path, "camera_matrix", "fx, fy must be positive");
  out.params.initPersProjWithDistortion(fx, fy, cx, cy, k1,
                                        fit_kdu(k1, fx, fy, cx, cy, out.width, out.height));
  return out;
}

void check_image_size(const CameraModel& camera, unsigned image_width, unsigned image_height,
                      const std::string& image_name) {
  if (image_width != camera.width || image_height != camera.height)
    throw FormatError(image_name, "size",
                      "image is " + std::to_string(image_width) + "x" +
                          std::to_string(image_height) + " px but camera '" + camera.name +
                          "' is calibrated for " + std::to_string(camera.width) + "x" +
                          std::to_string(camera.height));
}

}  // namespace omni::vision
