#include "core/calibration/visp_camera.hpp"

#include <unistd.h>

#include <visp3/core/vpCameraParameters.h>
#include <visp3/core/vpXmlParserCamera.h>
#include <cstdio>

#include "core/common/error.hpp"
#include "core/io/atomic_file.hpp"

namespace omni {

vpCameraParameters to_visp(const PinholeKud& cam) {
  cam.validate();
  vpCameraParameters out;
  out.initPersProjWithDistortion(cam.px, cam.py, cam.u0, cam.v0, cam.kud, cam.kdu);
  return out;
}

PinholeKud from_visp(const vpCameraParameters& cam) {
  PinholeKud out;
  out.px = cam.get_px();
  out.py = cam.get_py();
  out.u0 = cam.get_u0();
  out.v0 = cam.get_v0();
  if (cam.get_projModel() == vpCameraParameters::perspectiveProjWithDistortion) {
    out.kud = cam.get_kud();
    out.kdu = cam.get_kdu();
  }
  return out;
}

void write_visp_xml(const std::string& path, const std::string& name, const PinholeKud& cam,
                    unsigned width, unsigned height) {
  // ViSP writes the file itself; write it beside the target under a temporary name, then move its
  // content into place atomically.
  const std::string tmp = path + ".visp-" + std::to_string(::getpid()) + ".xml";
  std::remove(tmp.c_str());
  vpXmlParserCamera parser;
  if (parser.save(to_visp(cam), tmp, name, width, height) != vpXmlParserCamera::SEQUENCE_OK) {
    std::remove(tmp.c_str());
    throw Error(path + ": ViSP could not write camera '" + name + "'");
  }
  std::string content;
  try {
    content = io::read_file(tmp);
  } catch (...) {
    std::remove(tmp.c_str());
    throw;
  }
  std::remove(tmp.c_str());
  io::write_file_atomic(path, content);
}

PinholeKud read_visp_xml(const std::string& path, const std::string& name, unsigned width,
                         unsigned height) {
  (void)io::read_file(path);  // FormatError naming the file if it cannot be read
  vpXmlParserCamera parser;
  vpCameraParameters cam;
  if (parser.parse(cam, path, name, vpCameraParameters::perspectiveProjWithDistortion, width,
                   height) != vpXmlParserCamera::SEQUENCE_OK) {
    throw FormatError(path, "camera " + name,
                      "no camera of that name with model perspectiveProjWithDistortion");
  }
  return from_visp(cam);
}

}  // namespace omni
