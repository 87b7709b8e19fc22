// The closed loop at point level: the true (skewed, encoder-error) stage model projects the target,
// the TrackingLoop servos a simulated stage; every figure is judged against the truth.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "core/common/error.hpp"
#include "plugin/tracking/track_run.hpp"
#include "tests/support/test_files.hpp"

using namespace omni;
using namespace omni::tracking;

namespace {
constexpr double kDeg = 3.14159265358979323846 / 180.0;

using test::share_path;

// The measurement noise the simulation injects: E|e| of a 3D Gaussian with the given σ's is
// below √(σx² + σy² + σz²); the encoder adds σ_enc·distance per axis.
double noise_rms_m(const PointSimulationOptions& o, double distance_m) {
  const double enc = o.stage.reading_sigma_rad * distance_m;
  return std::sqrt(2 * o.lateral_sigma_m * o.lateral_sigma_m + o.depth_sigma_m * o.depth_sigma_m +
                   2 * enc * enc);
}
// The simulated reference session following the jump trajectory, point level.
TrackRequest jump_request() {
  TrackRequest r;
  r.session_path = share_path("sessions/sim-paper-2024.json");
  r.trajectory_path = share_path("trajectories/jump.json");
  r.mode = "point";
  return r;
}
}  // namespace

TEST_CASE("the loop converges from an offset at about the servo gain", "[tracking]") {
  PointSimulationOptions o = default_point_simulation();
  o.start_pan_offset_rad = 4.0 * kDeg;
  o.start_tilt_offset_rad = -2.5 * kDeg;
  o.duration_s = 3.0;
  const auto res = run_point_simulation(Trajectory::stationary({0.0, 0.1, 2.0}, 3.0), o);
  REQUIRE(res.records.size() == 90);
  const double e0 = res.records.front().result.pixel_error_px.norm();
  CHECK(e0 > 500.0);  // 4° off is ≈ 600 px
  // After 1 s the error has decayed by about exp(−λ) (stage latency and the acquiring frames
  // make it a little slower); after 2.5 s it is at the noise level.
  const double e1 = res.records[29].result.pixel_error_px.norm();
  CHECK(e1 < e0 * std::exp(-o.tracking.servo.gain_per_s * 1.0) * 3.0);
  CHECK(e1 > e0 * std::exp(-o.tracking.servo.gain_per_s * 1.0) * 0.2);
  CHECK(res.records.back().result.pixel_error_px.norm() < 1.0);
  CHECK(res.summary.lock_lost_frames == 0);
  CHECK(res.summary.limit_hits == 0);
}

TEST_CASE("T2 rail at 100 mm/s: lock kept, points within the noise", "[tracking]") {
  PointSimulationOptions o = default_point_simulation();
  const auto res =
      run_point_simulation(Trajectory::load(share_path("trajectories/t2-rail-100mms.json")), o);
  const TrackingSummary& s = res.summary;
  CHECK(s.frames == 570);
  CHECK(s.lock_lost_frames == 0);
  CHECK(s.measured_points == s.frames);
  CHECK(s.mean_abs_err_mm <= 0.3);  // the issue's goal
  // Against the injected noise: the mean |e| is below its RMS, the max below ~4.5 RMS.
  const double rms_mm = noise_rms_m(o, 2.2) * 1e3;
  CHECK(s.mean_abs_err_mm < rms_mm);
  CHECK(s.max_abs_err_mm < 4.5 * rms_mm);
  // Once locked, the feed-forward keeps the target within a pixel of the goal.
  CHECK(s.max_pixel_error_settled_px < 1.0);
  CHECK(s.limit_hits == 0);
}

TEST_CASE("360° walk at 10°/s: lock kept all the way round", "[tracking]") {
  PointSimulationOptions o = default_point_simulation();
  const auto res =
      run_point_simulation(Trajectory::load(share_path("trajectories/walk-360.json")), o);
  const TrackingSummary& s = res.summary;
  CHECK(s.lock_lost_frames == 0);
  CHECK(s.reacquisitions == 0);
  CHECK(s.pan_max_deg - s.pan_min_deg > 355.0);
  CHECK(s.mean_abs_err_mm < noise_rms_m(o, 2.2) * 1e3);
  CHECK(s.max_pixel_error_settled_px < 5.0);
  CHECK(s.limit_hits == 0);
}

TEST_CASE("a sudden jump: loss, stop, search, re-acquisition", "[tracking][loss]") {
  PointSimulationOptions o = default_point_simulation();
  const auto res = run_point_simulation(Trajectory::load(share_path("trajectories/jump.json")), o);
  const TrackingSummary& s = res.summary;
  CHECK(s.reacquisitions == 1);
  CHECK(s.lock_lost_frames > 0);
  // The jump is 16.7° for a 10.1° half field of view; measured 2.43 s (docs/tracking.md).
  CHECK(s.max_reacquire_s < 3.0);
  // It ends locked on the new position.
  const FrameRecord& last = res.records.back();
  CHECK(last.result.state == servo::LockState::kTracking);
  CHECK(last.result.pixel_error_px.norm() < 1.0);
  CHECK(last.abs_err_m < 4.5 * noise_rms_m(o, 2.1));
  // The stage was stopped before the search started: no frame searches before a stop frame.
  bool stopped = false, searched_before_stop = false;
  for (const FrameRecord& r : res.records) {
    if (r.result.state == servo::LockState::kStopping) stopped = true;
    if (r.result.state == servo::LockState::kSearching && !stopped) searched_before_stop = true;
  }
  CHECK(stopped);
  CHECK_FALSE(searched_before_stop);
}

TEST_CASE("a short occlusion is coasted through; a long one is searched and re-acquired",
          "[tracking][loss]") {
  PointSimulationOptions o = default_point_simulation();
  const Trajectory rail = Trajectory::load(share_path("trajectories/t2-rail-100mms.json"));
  SECTION("two frames hidden") {
    // A trajectory with an occlusion: build it from a file in a temp folder.
    const std::string path = std::string(std::getenv("OMNI_BINARY_DIR")) + "/occl_short.json";
    REQUIRE(std::system(("sed 's/\"orientation\": \"fixed\"/\"orientation\": \"fixed\", "
                         "\"occlusions\": [{\"from_s\": 5.0, \"to_s\": 5.06}]/' " +
                         share_path("trajectories/t2-rail-100mms.json") + " > " + path)
                            .c_str()) == 0);
    const auto res = run_point_simulation(Trajectory::load(path), o);
    CHECK(res.summary.lock_lost_frames == 2);
    CHECK(res.summary.reacquisitions == 0);
    CHECK(res.summary.max_pixel_error_settled_px < 2.0);
  }
  SECTION("one second hidden while moving") {
    const std::string path = std::string(std::getenv("OMNI_BINARY_DIR")) + "/occl_long.json";
    REQUIRE(std::system(("sed 's/\"orientation\": \"fixed\"/\"orientation\": \"fixed\", "
                         "\"occlusions\": [{\"from_s\": 5.0, \"to_s\": 6.0}]/' " +
                         share_path("trajectories/t2-rail-100mms.json") + " > " + path)
                            .c_str()) == 0);
    const auto res = run_point_simulation(Trajectory::load(path), o);
    CHECK(res.summary.reacquisitions == 1);
    CHECK(res.summary.lock_lost_frames >= 30);
    // The search holds the predicted path first, so the target is met as it reappears (it
    // took 7.3 s when the spiral opened at once and passed the target's path too early).
    CHECK(res.summary.max_reacquire_s < 1.5);
    CHECK(res.records.back().result.state == servo::LockState::kTracking);
    CHECK(res.summary.limit_hits == 0);
  }
  (void)rail;
}

TEST_CASE("stage limits are never exceeded, even when the target leaves the range",
          "[tracking][limits]") {
  PointSimulationOptions o = default_point_simulation();
  o.stage.limits.pan.min_rad = -8.0 * kDeg;
  o.stage.limits.pan.max_rad = 8.0 * kDeg;
  o.stage.limits.tilt.min_rad = -5.0 * kDeg;
  o.stage.limits.tilt.max_rad = 5.0 * kDeg;
  // The rail spans ±25° of pan: the target walks out of the stage's reach on both sides.
  const std::string path = std::string(std::getenv("OMNI_BINARY_DIR")) + "/rail_mid.json";
  REQUIRE(std::system(("sed 's/\"p_mm\": \\[-950.0/\"p_mm\": [0.0/' " +
                       share_path("trajectories/t2-rail-100mms.json") + " > " + path)
                          .c_str()) == 0);
  const auto res = run_point_simulation(Trajectory::load(path), o);
  CHECK(res.summary.limit_hits == 0);
  for (const FrameRecord& r : res.records) {
    const double pan_reading = o.truth.encoder1.reading_from_true(r.pan_true_rad);
    const double tilt_reading = o.truth.encoder2.reading_from_true(r.tilt_true_rad);
    CHECK(pan_reading <= o.stage.limits.pan.max_rad + 1e-9);
    CHECK(pan_reading >= o.stage.limits.pan.min_rad - 1e-9);
    CHECK(tilt_reading <= o.stage.limits.tilt.max_rad + 1e-9);
    CHECK(tilt_reading >= o.stage.limits.tilt.min_rad - 1e-9);
  }
  CHECK(res.summary.lock_lost_frames > 0);  // it had to let the target go
}

TEST_CASE("the time offset matters, and the loop's parameter corrects it", "[tracking][time]") {
  PointSimulationOptions o = default_point_simulation();
  o.true_time_offset_s = 0.025;  // the stage clock is 25 ms ahead of the camera's
  const Trajectory rail = Trajectory::load(share_path("trajectories/t2-rail-100mms.json"));
  const auto wrong = run_point_simulation(rail, o);
  o.tracking.angles.time_offset_s = 0.025;
  const auto right = run_point_simulation(rail, o);
  // 25 ms at ≈ 0.05 rad/s of pan, 2 m away: ≈ 2.5 mm of error along the rail.
  CHECK(wrong.summary.mean_abs_err_mm > 1.5);
  CHECK(right.summary.mean_abs_err_mm < noise_rms_m(o, 2.2) * 1e3);
}

TEST_CASE("small calibration errors do not break the loop", "[tracking]") {
  PointSimulationOptions o = default_point_simulation();
  o.calibrated.axis1 = AxisLine::make(o.truth.axis1.direction + Eigen::Vector3d(2e-3, 0, 1e-3),
                                      o.truth.axis1.point + Eigen::Vector3d(1e-3, 0, 0));
  o.calibrated.encoder1 = EncoderModel{};  // the harmonics unknown
  const auto res =
      run_point_simulation(Trajectory::load(share_path("trajectories/t2-rail-100mms.json")), o);
  CHECK(res.summary.lock_lost_frames == 0);
  CHECK(res.summary.max_pixel_error_settled_px < 2.0);
}

TEST_CASE("bad requests are refused with typed errors", "[tracking]") {
  TrackRequest r;
  r.session_path = share_path("sessions/sim-paper-2024.json");
  r.duration_s = -1;
  CHECK_THROWS_AS(run_track(r), InvalidArgument);
  r.duration_s = 1;
  r.trajectory_path = share_path("trajectories/README.md");
  CHECK_THROWS_AS(run_track(r), FormatError);
  r.session_path = share_path("trajectories/jump.json");
  r.trajectory_path.clear();
  CHECK_THROWS_AS(run_track(r), FormatError);
}

TEST_CASE("point level: Σ_p matches the noise the observer injects", "[tracking][covariance]") {
  PointSimulationOptions o = default_point_simulation();
  o.time_sigma_s = 0.0;  // the simulation's timing is exact: no timing term
  const Trajectory rail = Trajectory::load(share_path("trajectories/t2-rail-100mms.json"));
  const auto exact = run_point_simulation(rail, o);
  const TrackingSummary& s = exact.summary;
  CHECK(s.calibration == "truth");
  CHECK(s.covariance_points == s.measured_points);
  CHECK(s.measured_points == 570);
  // NEES of a 3D Gaussian has mean 3; the loop interpolates between two noisy readings, which
  // averages some reading noise away, so a little below 3 is expected.
  CHECK(s.nees_mean > 2.3);
  CHECK(s.nees_mean < 3.5);
  CHECK(s.coverage95 > 0.9);
  // The record's point is the loop's measured point, with its Σ_p.
  for (const FrameRecord& r : exact.records) {
    REQUIRE(r.point.has_value());
    REQUIRE(r.point->ok() == r.result.measured);
    if (r.result.measured) REQUIRE((r.point->p_in_ref - r.result.p_in_ref).norm() < 1e-9);
  }
  // The nominal timing σ (0.5 ms) widens Σ_p where the stage turns: more conservative here.
  o.time_sigma_s = 0.5e-3;
  const auto nominal = run_point_simulation(rail, o);
  CHECK(nominal.summary.mean_sigma_mm > s.mean_sigma_mm);
  CHECK(nominal.summary.nees_mean < s.nees_mean);
  CHECK(nominal.summary.mean_abs_err_mm == Approx(s.mean_abs_err_mm));  // same noise draws
}

TEST_CASE("a wrong calibration shows in the error, and not in its own Σ_p",
          "[tracking][covariance]") {
  PointSimulationOptions o = default_point_simulation();
  const Trajectory rail = Trajectory::load(share_path("trajectories/t2-rail-100mms.json"));
  const auto right = run_point_simulation(rail, o);
  // The pan axis 2 mm off sideways (a calibration that claims zero covariance).
  TwoAxisModel wrong = o.truth;
  wrong.axis1 = AxisLine::make(o.truth.axis1.direction,
                               o.truth.axis1.point + Eigen::Vector3d(2e-3, 0.0, 0.0));
  o.calibration = nominal_calibration(wrong, o.stage);
  o.calibration_name = "axis1-2mm-off";
  const auto bad = run_point_simulation(rail, o);
  CHECK(bad.summary.calibration == "axis1-2mm-off");
  CHECK(bad.summary.lock_lost_frames == 0);
  // Moving a rotation axis by Δ moves the points by (I − R(α))·Δ: zero at pan 0, ≈ 0.87 mm at the
  // rail's ends (±25°).
  CHECK(bad.summary.mean_abs_err_mm > 2.0 * right.summary.mean_abs_err_mm);
  CHECK(bad.summary.max_abs_err_mm > 0.6);
  CHECK(bad.summary.coverage95 < right.summary.coverage95 - 0.2);
  CHECK(bad.summary.nees_mean > 3.0 * right.summary.nees_mean);
}

TEST_CASE("run_track on the simulated session reports the issue's JSON keys and a CSV",
          "[tracking][cli]") {
  TrackRequest r = jump_request();
  const PointSimulationResult res = run_track(r);
  const nlohmann::json j = to_json(res.summary);
  for (const char* key : {"frames", "rate_hz", "lock_lost_frames", "reacquisitions",
                          "mean_abs_err_mm", "max_abs_err_mm", "max_pixel_error_px", "calibration",
                          "coverage95", "nees_mean", "mean_sigma_mm", "covariance_points",
                          "time_sigma_ms", "true_time_offset_ms", "assumed_time_offset_ms"}) {
    CHECK(j.contains(key));
  }
  CHECK(j["frames"] == 270);
  CHECK(j["reacquisitions"] == 1);
  CHECK(j["mode"] == "point");
  // The session's calibration (estimated from images), not the rig's truth.
  CHECK(j["calibration"] == "paper-2024-calibration.json");
  CHECK(j["time_sigma_ms"] == Approx(0.5));
  CHECK(j["covariance_points"] == j["measured_points"]);
  CHECK(j["coverage95"].get<double>() > 0.8);
  const std::string csv = std::string(std::getenv("OMNI_BINARY_DIR")) + "/track_points.csv";
  write_frames_csv(csv, res.records);
  std::ifstream in(csv);
  std::string line;
  int lines = 0;
  std::string header;
  while (std::getline(in, line)) {
    if (lines == 0) header = line;
    ++lines;
  }
  CHECK(lines == 271);  // header + one row per frame
  CHECK(header ==
        "frame,t_s,state,measured,x_mm,y_mm,z_mm,true_x_mm,true_y_mm,true_z_mm,err_mm,"
        "pixel_err_px,pan_deg,tilt_deg,true_pan_deg,true_tilt_deg,note,sx_mm,sy_mm,sz_mm");
  r.mode = "bogus";
  CHECK_THROWS_AS(run_track(r), InvalidArgument);
  r.mode = "point";
  r.time_sigma_ms = -1;
  CHECK_THROWS_AS(run_track(r), InvalidArgument);
}

TEST_CASE("run_track with a sink keeps no record, streams every frame, and sums up the same",
          "[tracking][cli]") {
  TrackRequest r = jump_request();
  const PointSimulationResult kept = run_track(r);
  const std::string dir = std::getenv("OMNI_BINARY_DIR");
  const std::string streamed_csv = dir + "/track_points_streamed.csv";
  const std::string kept_csv = dir + "/track_points_kept.csv";
  std::vector<int> frame_ids;
  PointSimulationResult streamed;
  {
    FramesCsvStream csv(streamed_csv);
    streamed = run_track(r, [&](const FrameRecord& rec) {
      frame_ids.push_back(rec.result.frame_id);
      csv.write(rec);
    });
  }
  CHECK(streamed.records.empty());
  REQUIRE(frame_ids.size() == kept.records.size());
  for (size_t k = 0; k < frame_ids.size(); ++k)
    CHECK(frame_ids[k] == kept.records[k].result.frame_id);
  // The same seed gives the same run; the summary gathered frame by frame equals the one from the
  // kept records (rate keys are wall time and differ).
  nlohmann::json a = to_json(streamed.summary), b = to_json(kept.summary);
  for (nlohmann::json* j : {&a, &b}) {
    j->erase("rate_hz");
    j->erase("tracking_rate_hz");
  }
  CHECK(a == b);
  TrackingSummary recomputed = kept.summary;
  summarise_errors(kept.records, recomputed);
  CHECK(to_json(recomputed) == to_json(kept.summary));
  // The streamed file holds the same rows as the one written at the end.
  write_frames_csv(kept_csv, kept.records);
  const auto rows = [](const std::string& path) {
    std::ifstream in(path);
    std::vector<std::string> out;
    for (std::string line; std::getline(in, line);) {
      out.push_back(line.substr(0, line.find(',', line.find(',') + 1)));  // frame and t_s
    }
    return out;
  };
  CHECK(rows(streamed_csv) == rows(kept_csv));
  CHECK_THROWS_AS(FramesCsvStream(dir + "/no-such-folder/points.csv"), Error);
}

TEST_CASE("run_track: a session without a calibration runs on the truth", "[tracking][cli]") {
  // The simulated session with absolute paths and no "calibration" key.
  const std::string path = std::string(std::getenv("OMNI_BINARY_DIR")) + "/sim_nocal.json";
  {
    std::ofstream out(path);
    out << R"({"format": "omnimeter.session", "version": 1, "instrument": "rig", "camera": "sim",)"
        << R"( "stage": "sim:", "rig": ")" << share_path("rigs/paper-2024.json") << R"("})";
  }
  TrackRequest r;
  r.session_path = path;
  r.mode = "point";
  r.duration_s = 2.0;
  const PointSimulationResult res = run_track(r);
  CHECK(res.summary.calibration == "truth");
  CHECK(to_json(res.summary)["calibration"] == "truth");
  CHECK(res.summary.covariance_points == res.summary.measured_points);
}
