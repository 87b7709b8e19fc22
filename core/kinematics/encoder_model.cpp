#include "core/kinematics/encoder_model.hpp"

#include <cmath>

#include "core/common/error.hpp"

namespace omni {

double EncoderModel::derivative(double reading_rad) const {
  double d = scale;
  for (int h = 0; h < kHarmonics; ++h) {
    d += amplitude_rad[h] * (h + 1) * std::cos((h + 1) * reading_rad + phase_rad[h]);
  }
  return d;
}

double EncoderModel::reading_from_true(double true_rad) const {
  if (!std::isfinite(true_rad)) {
    throw InvalidArgument("EncoderModel::reading_from_true: non-finite angle");
  }
  double r = true_rad / scale;
  for (int it = 0; it < 20; ++it) {
    const double f = true_from_reading(r) - true_rad;
    const double step = f / derivative(r);
    r -= step;
    if (std::abs(step) < 1e-15) break;
  }
  return r;
}

}  // namespace omni
