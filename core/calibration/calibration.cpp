#include "core/calibration/calibration.hpp"

#include <cmath>
#include <ctime>

#include "core/common/error.hpp"

namespace omni {

EncoderLinear EncoderLinear::from_model(const EncoderModel& m) {
  EncoderLinear out;
  out.p[0] = m.scale;
  for (int h = 0; h < EncoderModel::kHarmonics; ++h) {
    out.p[1 + 2 * h] = m.amplitude_rad[h] * std::cos(m.phase_rad[h]);
    out.p[2 + 2 * h] = m.amplitude_rad[h] * std::sin(m.phase_rad[h]);
  }
  return out;
}

EncoderModel EncoderLinear::to_model() const {
  EncoderModel m;
  m.scale = p[0];
  for (int h = 0; h < EncoderModel::kHarmonics; ++h) {
    const double b = p[1 + 2 * h];
    const double c = p[2 + 2 * h];
    m.amplitude_rad[h] = std::hypot(b, c);
    m.phase_rad[h] = (b == 0 && c == 0) ? 0.0 : std::atan2(c, b);
  }
  return m;
}

const std::array<std::string, Calibration::kNumParameters>& Calibration::parameter_names() {
  static const std::array<std::string, kNumParameters> names{
      "axis1.d0",    "axis1.d1",    "axis1.d2",    "axis1.d3",       "axis2.d0",
      "axis2.d1",    "axis2.d2",    "axis2.d3",    "encoder1.scale", "encoder1.b1",
      "encoder1.c1", "encoder1.b2", "encoder1.c2", "encoder2.scale", "encoder2.b1",
      "encoder2.c1", "encoder2.b2", "encoder2.c2"};
  return names;
}

double Calibration::sigma(int i) const {
  if (i < 0 || i >= kNumParameters) {
    throw InvalidArgument("Calibration::sigma: index " + std::to_string(i) + " out of range");
  }
  return std::sqrt(std::max(0.0, covariance(i, i)));
}

std::string utc_now_iso8601() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::string software_version() {
#ifdef OMNI_SOFTWARE_VERSION
  return OMNI_SOFTWARE_VERSION;
#else
  return "unknown";
#endif
}

}  // namespace omni
