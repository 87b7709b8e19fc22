#include "core/calibration/calibration_file.hpp"

#include <cmath>

#include "core/common/error.hpp"
#include "core/io/atomic_file.hpp"
#include "core/io/json_file.hpp"

namespace omni {
namespace {

using nlohmann::json;

json vec(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

json encoder_json(const EncoderModel& m) {
  json h = json::array();
  for (int i = 0; i < EncoderModel::kHarmonics; ++i) {
    h.push_back(
        {{"order", i + 1}, {"amplitude_rad", m.amplitude_rad[i]}, {"phase_rad", m.phase_rad[i]}});
  }
  return {{"scale", m.scale}, {"harmonics", h}};
}

const char* parameter_unit(int i) {
  if (i < 8) return (i % 4) < 2 ? "rad" : "m";
  return (i - 8) % 5 == 0 ? "1" : "rad";
}

AxisLine read_axis(const io::JsonFile& f, const std::string& key) {
  const Eigen::Vector3d d = f.vec3(f.root(), key + ".direction");
  const Eigen::Vector3d p = f.vec3(f.root(), key + ".point_m");
  if (std::abs(d.norm() - 1.0) > 1e-6) {
    f.fail(key + ".direction", "expected a unit vector, its norm is " + std::to_string(d.norm()));
  }
  return AxisLine::make(d, p);
}

EncoderModel read_encoder(const io::JsonFile& f, const std::string& key) {
  EncoderModel m;
  m.scale = f.number(f.root(), key + ".scale");
  if (!(m.scale > 0)) f.fail(key + ".scale", "expected a positive scale");
  const json& h = f.at(f.root(), key + ".harmonics");
  if (!h.is_array() || h.size() != static_cast<size_t>(EncoderModel::kHarmonics)) {
    f.fail(key + ".harmonics",
           "expected an array of " + std::to_string(EncoderModel::kHarmonics) + " harmonics");
  }
  for (int i = 0; i < EncoderModel::kHarmonics; ++i) {
    const std::string where = key + ".harmonics[" + std::to_string(i) + "]";
    if (f.integer(h[i], "order", where) != i + 1)
      f.fail(where + ".order", "expected " + std::to_string(i + 1));
    m.amplitude_rad[i] = f.number(h[i], "amplitude_rad", where);
    m.phase_rad[i] = f.number(h[i], "phase_rad", where);
  }
  return m;
}

}  // namespace

std::string calibration_to_json(const Calibration& cal) {
  json doc = io::make_document(kCalibrationFormat, kCalibrationVersion);
  doc["axes"] = {
      {"axis1",
       {{"direction", vec(cal.model.axis1.direction)}, {"point_m", vec(cal.model.axis1.point)}}},
      {"axis2",
       {{"direction", vec(cal.model.axis2.direction)}, {"point_m", vec(cal.model.axis2.point)}}}};
  doc["encoders"] = {{"encoder1", encoder_json(cal.model.encoder1)},
                     {"encoder2", encoder_json(cal.model.encoder2)}};
  doc["repeatability_rad"] = {{"pan", cal.pan_repeatability_rad},
                              {"tilt", cal.tilt_repeatability_rad}};
  json names = json::array(), est = json::array(), units = json::array(), rows = json::array();
  for (int i = 0; i < Calibration::kNumParameters; ++i) {
    names.push_back(Calibration::parameter_names()[i]);
    est.push_back(cal.estimated[i]);
    units.push_back(parameter_unit(i));
    json row = json::array();
    for (int j = 0; j < Calibration::kNumParameters; ++j) row.push_back(cal.covariance(i, j));
    rows.push_back(row);
  }
  doc["covariance"] = {
      {"parameters", names}, {"estimated", est}, {"units", units}, {"matrix", rows}};
  const ResidualStats& r = cal.residuals;
  doc["residuals"] = {{"observations", r.observations},
                      {"rms_px", r.rms_px},
                      {"max_px", r.max_px},
                      {"outliers", r.outliers},
                      {"pixel_sigma_px", r.pixel_sigma_px},
                      {"circle_rms_m", r.circle_rms_m},
                      {"per_camera_rms_px", r.per_camera_rms_px}};
  if (cal.valid_range.known) {
    const ReadingRange& v = cal.valid_range;
    constexpr double d = 180.0 / M_PI;
    doc["valid_range_deg"] = {{"pan", {v.pan_min_rad * d, v.pan_max_rad * d}},
                              {"tilt", {v.tilt_min_rad * d, v.tilt_max_rad * d}}};
  }
  const Provenance& p = cal.provenance;
  doc["provenance"] = {{"software_version", p.software_version},
                       {"method", p.method},
                       {"date_utc", p.date_utc},
                       {"inputs", p.inputs},
                       {"notes", p.notes}};
  return doc.dump(2) + "\n";
}

void write_calibration(const std::string& path, const Calibration& cal) {
  if (!cal.covariance.allFinite()) {
    throw InvalidArgument("write_calibration: the covariance is not finite");
  }
  io::write_file_atomic(path, calibration_to_json(cal));
}

Calibration read_calibration(const std::string& path) {
  const io::JsonFile f = io::JsonFile::load(path, kCalibrationFormat, kCalibrationVersion);
  Calibration cal;
  try {
    cal.model.axis1 = read_axis(f, "axes.axis1");
    cal.model.axis2 = read_axis(f, "axes.axis2");
  } catch (const InvalidArgument& e) {
    f.fail("axes", e.what());
  }
  cal.model.encoder1 = read_encoder(f, "encoders.encoder1");
  cal.model.encoder2 = read_encoder(f, "encoders.encoder2");
  cal.pan_repeatability_rad = f.number(f.root(), "repeatability_rad.pan");
  cal.tilt_repeatability_rad = f.number(f.root(), "repeatability_rad.tilt");
  if (cal.pan_repeatability_rad < 0 || cal.tilt_repeatability_rad < 0) {
    f.fail("repeatability_rad", "expected values >= 0");
  }
  const json& names = f.at(f.root(), "covariance.parameters");
  const json& est = f.at(f.root(), "covariance.estimated");
  const json& m = f.at(f.root(), "covariance.matrix");
  const size_t n = Calibration::kNumParameters;
  if (!names.is_array() || names.size() != n || !est.is_array() || est.size() != n ||
      !m.is_array() || m.size() != n) {
    f.fail("covariance", "expected 18 parameters, 18 flags and 18 rows");
  }
  for (size_t i = 0; i < n; ++i) {
    if (!names[i].is_string() || names[i].get<std::string>() != Calibration::parameter_names()[i]) {
      f.fail("covariance.parameters[" + std::to_string(i) + "]",
             "expected \"" + Calibration::parameter_names()[i] + "\"");
    }
    if (!est[i].is_boolean())
      f.fail("covariance.estimated[" + std::to_string(i) + "]", "expected true or false");
    cal.estimated[i] = est[i].get<bool>();
    if (!m[i].is_array() || m[i].size() != n) {
      f.fail("covariance.matrix[" + std::to_string(i) + "]", "expected a row of 18 numbers");
    }
    for (size_t j = 0; j < n; ++j) {
      if (!m[i][j].is_number() || !std::isfinite(m[i][j].get<double>())) {
        f.fail("covariance.matrix[" + std::to_string(i) + "][" + std::to_string(j) + "]",
               "expected a finite number");
      }
      cal.covariance(i, j) = m[i][j].get<double>();
    }
  }
  const double asym = (cal.covariance - cal.covariance.transpose()).cwiseAbs().maxCoeff();
  if (asym > 1e-12 * (1.0 + cal.covariance.cwiseAbs().maxCoeff())) {
    f.fail("covariance.matrix", "the matrix is not symmetric");
  }
  ResidualStats& r = cal.residuals;
  r.observations = f.integer(f.root(), "residuals.observations");
  r.rms_px = f.number(f.root(), "residuals.rms_px");
  r.max_px = f.number(f.root(), "residuals.max_px");
  r.outliers = f.integer(f.root(), "residuals.outliers");
  r.pixel_sigma_px = f.number(f.root(), "residuals.pixel_sigma_px");
  r.circle_rms_m = f.number_or(f.root(), "residuals.circle_rms_m", 0.0);
  if (f.has(f.root(), "residuals.per_camera_rms_px")) {
    const json& pc = f.at(f.root(), "residuals.per_camera_rms_px");
    if (!pc.is_array()) f.fail("residuals.per_camera_rms_px", "expected an array of numbers");
    for (const auto& v : pc) {
      if (!v.is_number()) f.fail("residuals.per_camera_rms_px", "expected an array of numbers");
      r.per_camera_rms_px.push_back(v.get<double>());
    }
  }
  if (f.has(f.root(), "valid_range_deg")) {  // optional in v1: older files have none
    ReadingRange& v = cal.valid_range;
    double* out[2][2] = {{&v.pan_min_rad, &v.pan_max_rad}, {&v.tilt_min_rad, &v.tilt_max_rad}};
    const char* axes[2] = {"pan", "tilt"};
    for (int k = 0; k < 2; ++k) {
      const std::string key = std::string("valid_range_deg.") + axes[k];
      const json& a = f.at(f.root(), key);
      if (!a.is_array() || a.size() != 2 || !a[0].is_number() || !a[1].is_number() ||
          !std::isfinite(a[0].get<double>()) || !std::isfinite(a[1].get<double>()) ||
          a[0].get<double>() > a[1].get<double>()) {
        f.fail(key, "expected [min, max] in degrees, min <= max");
      }
      *out[k][0] = a[0].get<double>() * M_PI / 180.0;
      *out[k][1] = a[1].get<double>() * M_PI / 180.0;
    }
    v.known = true;
  }
  Provenance& p = cal.provenance;
  p.software_version = f.string(f.root(), "provenance.software_version");
  p.method = f.string(f.root(), "provenance.method");
  p.date_utc = f.string(f.root(), "provenance.date_utc");
  p.notes = f.has(f.root(), "provenance.notes") ? f.string(f.root(), "provenance.notes") : "";
  const json& inputs = f.at(f.root(), "provenance.inputs");
  if (!inputs.is_array()) f.fail("provenance.inputs", "expected an array of strings");
  for (const auto& v : inputs) {
    if (!v.is_string()) f.fail("provenance.inputs", "expected an array of strings");
    p.inputs.push_back(v.get<std::string>());
  }
  return cal;
}

}  // namespace omni
