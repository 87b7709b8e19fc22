#include "plugin/study/scoring.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace omni::study {
namespace {
constexpr double kChi2_3_95 = 7.814727903251178;
}  // namespace

double ErrorStats::mean_abs_mm() const {
  if (errors_m.empty()) return 0;
  double s = 0;
  for (double e : errors_m) s += std::abs(e);
  return 1e3 * s / errors_m.size();
}

double ErrorStats::max_abs_mm() const {
  double m = 0;
  for (double e : errors_m) m = std::max(m, std::abs(e));
  return 1e3 * m;
}

double ErrorStats::rms_mm() const {
  if (errors_m.empty()) return 0;
  double s = 0;
  for (double e : errors_m) s += e * e;
  return 1e3 * std::sqrt(s / errors_m.size());
}

void NeesStats::add(const Eigen::Vector3d& error_m, const Eigen::Matrix3d& covariance_m2) {
  const Eigen::LLT<Eigen::Matrix3d> llt(covariance_m2);
  if (llt.info() != Eigen::Success || !error_m.allFinite()) return;
  nees.push_back(error_m.dot(llt.solve(error_m)));
  predicted_m2.push_back(covariance_m2.trace() / 3.0);
  error_m2.push_back(error_m.squaredNorm() / 3.0);
}

double NeesStats::coverage95() const {
  if (nees.empty()) return 0;
  const auto inside =
      std::count_if(nees.begin(), nees.end(), [](double v) { return v <= kChi2_3_95; });
  return static_cast<double>(inside) / nees.size();
}

double NeesStats::mean() const {
  if (nees.empty()) return 0;
  return std::accumulate(nees.begin(), nees.end(), 0.0) / nees.size();
}

double NeesStats::rms_ratio() const {
  if (nees.empty()) return 0;
  const double e = std::accumulate(error_m2.begin(), error_m2.end(), 0.0);
  const double p = std::accumulate(predicted_m2.begin(), predicted_m2.end(), 0.0);
  return p > 0 ? std::sqrt(e / p) : 0;
}

LengthLine fit_length_line(const std::vector<double>& lengths_m, const std::vector<double>& dl_m) {
  LengthLine out;
  const size_t n = std::min(lengths_m.size(), dl_m.size());
  if (n == 0) return out;
  double sl = 0, sd = 0, sll = 0, sld = 0;
  for (size_t i = 0; i < n; ++i) {
    const double l = lengths_m[i], d = std::abs(dl_m[i]);
    sl += l, sd += d, sll += l * l, sld += l * d;
  }
  const double denom = n * sll - sl * sl;
  const double slope = denom > 0 ? (n * sld - sl * sd) / denom : 0.0;  // |Δl| per metre of L
  double a = 0;
  for (size_t i = 0; i < n; ++i) {
    a = std::max(a, std::abs(dl_m[i]) - std::max(slope, 0.0) * lengths_m[i]);
  }
  out.a_mm = a * 1e3;
  out.k = slope > 0 ? 1.0 / slope : std::numeric_limits<double>::infinity();
  return out;
}

}  // namespace omni::study
