#include "plugin/tracking/tracking_report.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/io/atomic_file.hpp"
#include "core/io/json_file.hpp"

namespace omni::tracking {

namespace {
constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;
constexpr double kChi2_3_95 = 7.814727903251178;  ///< χ²₃ quantile at 0.95

bool has_covariance(const FrameRecord& r) {
  return r.result.measured && r.point && r.point->ok() && r.point->covariance_m2.allFinite();
}
}  // namespace

std::optional<double> nees(const FrameRecord& r) {
  if (!has_covariance(r)) return std::nullopt;
  const Eigen::LLT<Eigen::Matrix3d> llt(r.point->covariance_m2);
  if (llt.info() != Eigen::Success) return std::nullopt;
  const Eigen::Vector3d e = r.result.p_in_ref - r.p_true_in_ref;
  return e.dot(llt.solve(e));
}

void summarise_errors(const std::vector<FrameRecord>& records, TrackingSummary& s) {
  double sum = 0.0;
  s.measured_points = 0;
  s.max_abs_err_mm = 0.0;
  s.max_pixel_error_px = 0.0;
  s.max_pixel_error_settled_px = 0.0;
  double locked_since = 0.0;
  bool locked = false;
  for (const FrameRecord& r : records) {
    const bool tracking = r.result.state == servo::LockState::kTracking;
    if (tracking && !locked) locked_since = r.result.stage_time_s;
    locked = tracking;
    if (!r.result.measured) continue;
    ++s.measured_points;
    sum += r.abs_err_m * 1e3;
    s.max_abs_err_mm = std::max(s.max_abs_err_mm, r.abs_err_m * 1e3);
    if (r.result.state == servo::LockState::kTracking) {
      s.max_pixel_error_px = std::max(s.max_pixel_error_px, r.result.pixel_error_px.norm());
      if (r.result.stage_time_s - locked_since >= s.settle_s) {
        s.max_pixel_error_settled_px =
            std::max(s.max_pixel_error_settled_px, r.result.pixel_error_px.norm());
      }
    }
  }
  s.mean_abs_err_mm = s.measured_points > 0 ? sum / s.measured_points : 0.0;
  s.covariance_points = 0;
  int inside = 0;
  double nees_sum = 0.0, sigma_sum = 0.0;
  for (const FrameRecord& r : records) {
    const std::optional<double> n = nees(r);
    if (!n) continue;
    ++s.covariance_points;
    nees_sum += *n;
    if (*n <= kChi2_3_95) ++inside;
    sigma_sum += std::sqrt(r.point->covariance_m2.trace() / 3.0) * 1e3;
  }
  const int cp = s.covariance_points;
  s.coverage95 = cp > 0 ? static_cast<double>(inside) / cp : 0.0;
  s.nees_mean = cp > 0 ? nees_sum / cp : 0.0;
  s.mean_sigma_mm = cp > 0 ? sigma_sum / cp : 0.0;
  double tracking_s = 0.0;
  int tracking_frames = 0;
  for (const FrameRecord& r : records) {
    if (r.result.state != servo::LockState::kTracking) continue;
    tracking_s += r.loop_s;
    ++tracking_frames;
  }
  s.tracking_rate_hz = tracking_s > 0.0 ? tracking_frames / tracking_s : 0.0;
  if (!records.empty()) {
    s.pan_min_deg = s.pan_max_deg = records.front().pan_true_rad * kRadToDeg;
    s.tilt_min_deg = s.tilt_max_deg = records.front().tilt_true_rad * kRadToDeg;
    for (const FrameRecord& r : records) {
      s.pan_min_deg = std::min(s.pan_min_deg, r.pan_true_rad * kRadToDeg);
      s.pan_max_deg = std::max(s.pan_max_deg, r.pan_true_rad * kRadToDeg);
      s.tilt_min_deg = std::min(s.tilt_min_deg, r.tilt_true_rad * kRadToDeg);
      s.tilt_max_deg = std::max(s.tilt_max_deg, r.tilt_true_rad * kRadToDeg);
    }
  }
}

nlohmann::json to_json(const TrackingSummary& s) {
  nlohmann::json j = io::make_document("omnimeter.tracking_report", 1);
  j["mode"] = s.mode;
  j["frames"] = s.frames;
  j["frame_rate_hz"] = s.frame_rate_hz;
  j["duration_s"] = s.duration_s;
  j["rate_hz"] = s.rate_hz;
  j["tracking_rate_hz"] = s.tracking_rate_hz;
  j["lock_lost_frames"] = s.lock_lost_frames;
  j["reacquisitions"] = s.reacquisitions;
  j["max_reacquire_s"] = s.max_reacquire_s;
  j["measured_points"] = s.measured_points;
  j["mean_abs_err_mm"] = s.mean_abs_err_mm;
  j["max_abs_err_mm"] = s.max_abs_err_mm;
  j["max_pixel_error_px"] = s.max_pixel_error_px;
  j["max_pixel_error_settled_px"] = s.max_pixel_error_settled_px;
  j["settle_s"] = s.settle_s;
  j["limit_hits"] = s.limit_hits;
  j["pan_range_deg"] = {s.pan_min_deg, s.pan_max_deg};
  j["tilt_range_deg"] = {s.tilt_min_deg, s.tilt_max_deg};
  j["calibration"] = s.calibration;
  j["covariance_points"] = s.covariance_points;
  j["coverage95"] = s.coverage95;
  j["nees_mean"] = s.nees_mean;
  j["mean_sigma_mm"] = s.mean_sigma_mm;
  j["time_sigma_ms"] = s.time_sigma_s * 1e3;
  j["true_time_offset_ms"] = s.true_time_offset_s * 1e3;
  j["assumed_time_offset_ms"] = s.assumed_time_offset_s * 1e3;
  return j;
}

void write_points_csv(const std::string& path, const std::vector<FrameRecord>& records) {
  std::ostringstream out;
  out.precision(10);
  out << "frame,t_s,state,measured,x_mm,y_mm,z_mm,true_x_mm,true_y_mm,true_z_mm,err_mm,"
         "pixel_err_px,pan_deg,tilt_deg,true_pan_deg,true_tilt_deg,note,sx_mm,sy_mm,sz_mm\n";
  for (const FrameRecord& r : records) {
    const FrameResult& f = r.result;
    const Eigen::Vector3d p = f.p_in_ref * 1e3, t = r.p_true_in_ref * 1e3;
    std::string note = f.note;
    std::replace(note.begin(), note.end(), ',', ';');
    out << f.frame_id << ',' << f.exposure_time_s << ',' << servo::to_string(f.state) << ','
        << (f.measured ? 1 : 0) << ',';
    if (f.measured) {
      out << p.x() << ',' << p.y() << ',' << p.z() << ',';
    } else {
      out << ",,,";
    }
    out << t.x() << ',' << t.y() << ',' << t.z() << ',';
    if (f.measured) {
      out << r.abs_err_m * 1e3 << ',' << f.pixel_error_px.norm() << ',';
    } else {
      out << ",,";
    }
    if (f.measured) {
      out << f.pan_reading_rad * kRadToDeg << ',' << f.tilt_reading_rad * kRadToDeg << ',';
    } else {
      out << ",,";
    }
    out << r.pan_true_rad * kRadToDeg << ',' << r.tilt_true_rad * kRadToDeg << ',' << note << ',';
    if (has_covariance(r)) {
      const Eigen::Vector3d sigma_mm = r.point->sigma_m() * 1e3;
      out << sigma_mm.x() << ',' << sigma_mm.y() << ',' << sigma_mm.z() << '\n';
    } else {
      out << ",,\n";
    }
  }
  io::write_file_atomic(path, out.str());
}

}  // namespace omni::tracking
