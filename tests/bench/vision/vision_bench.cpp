// Vision benchmark: on rendered 2592×1944 frames of the reference rig's target at 1.5–2 m,
// medians of: cold detection + pose (ours), tracking + pose (ours), OpenCV's findCirclesGrid +
// solvePnP on the same images in the same run, and the centre errors of both against the true
// projected dot centres. Prints JSON (stable keys) and writes it to --out FILE. Never asserts.
// Times are this thread's CPU time (one core; OpenCV is set to one thread so that both sides
// are measured alike); the *_wall_ms keys give the wall-clock medians of the same calls.
//
//   bench_vision [--out FILE] [--frames N] [--seed S]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>
#include <vector>

#include "core/sim/render.hpp"
#include "core/vision/circle_bias.hpp"
#include "core/vision/dot_detector.hpp"
#include "core/vision/dot_tracker.hpp"
#include "tests/bench/bench_main.hpp"
#include "tests/core/vision/fixtures.hpp"

using namespace omni;
using namespace omni::vision;
using Clock = std::chrono::steady_clock;

namespace {

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// CPU time of this thread [ms]: the cost on one core, unaffected by other processes sharing it.
double thread_cpu_ms() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

using test::paper_camera;

Rigid3d random_view(const DotTarget& t, std::mt19937_64& rng, double z_m) {
  std::uniform_real_distribution<double> u(-1, 1);
  const double tilt = 0.5 * std::abs(u(rng));  // up to ≈ 29°
  const double axis = M_PI * u(rng);
  const double spin = M_PI * u(rng);
  // Anywhere in the central 60 % of the field (the offsets drawn in one call's arguments, as
  // they always were, so that the draws keep their order).
  return test::view(t, z_m, tilt, axis, spin, 0.6 * 0.178 * z_m * u(rng) * 0.5,
                    0.6 * 0.134 * z_m * u(rng) * 0.5);
}

}  // namespace

int main(int argc, char** argv) {
  const bench::Args args = bench::parse_args("bench_vision", argc, argv);
  const int frames = static_cast<int>(args.frames.value_or(30));
  const uint64_t seed = args.seed.value_or(2024);
  const auto cam = paper_camera();
  const unsigned W = 2592, H = 1944;
  const DotTarget target;
  const sim::ImageFormation formation;  // blur 0.6 px, noise 2 grey, gradient 0.15
  std::mt19937_64 rng(seed);

  std::vector<double> cold_ms, track_ms, cv_ms, err2, cv_err2, cold_wall, track_wall, cv_wall;
  std::vector<double> render_ms;  // thread CPU of one rendered frame (the renderer, core/sim)
  cv::setNumThreads(1);
  int cold_fail = 0, track_fail = 0, cv_fail = 0, tracked_frames = 0;
  // OpenCV's camera (the same forward model: k1 = kud).
  const cv::Mat K = (cv::Mat_<double>(3, 3) << cam.px, 0, cam.u0, 0, cam.py, cam.v0, 0, 0, 1);
  const cv::Mat dist = (cv::Mat_<double>(1, 5) << cam.kud, 0, 0, 0, 0);
  std::vector<cv::Point3f> grid;
  for (int r = 0; r < target.rows; ++r)
    for (int c = 0; c < target.cols; ++c)
      grid.emplace_back(static_cast<float>(c * target.pitch_m),
                        static_cast<float>(r * target.pitch_m), 0.f);

  for (int f = 0; f < frames; ++f) {
    const double z = 1.5 + 0.5 * (f % 5) / 4.0;
    const Rigid3d pose = random_view(target, rng, z);
    const double r0 = thread_cpu_ms();
    const auto img = sim::render(cam, W, H, {{pose, target}}, formation, seed * 1000 + f);
    render_ms.push_back(thread_cpu_ms() - r0);
    const auto truth = sim::true_dot_centres(cam, pose, target);

    // Ours, cold.
    auto t0 = Clock::now();
    double c0 = thread_cpu_ms();
    TargetObservation obs;
    try {
      obs = detect_dot_target(img, cam, target);
      cold_ms.push_back(thread_cpu_ms() - c0);
      cold_wall.push_back(ms_since(t0));
      for (size_t k = 0; k < obs.dot_index.size(); ++k) {
        const auto& tp = truth[obs.dot_index[k]];
        err2.push_back((obs.centres_px[k] - Eigen::Vector2d(tp.get_u(), tp.get_v())).squaredNorm());
      }
    } catch (const std::exception& e) {
      ++cold_fail;
      std::fprintf(stderr, "frame %d: cold detection failed: %s\n", f, e.what());
    }

    // Ours, tracking: three more frames after small motions (0.5 mm, 0.05° each), tracked from
    // the first; the steady-state frames (2 and 3: vpDot2 already initialised) are timed.
    {
      DotTracker tracker(cam, target);
      try {
        tracker.process(img);
        Rigid3d moved = pose;
        for (int step = 1; step <= 3; ++step) {
          moved.translation() += Eigen::Vector3d(0.0005, -0.0003, 0.0004);
          moved.linear() =
              Eigen::AngleAxisd(0.0009, Eigen::Vector3d(0.3, 1, 0.2).normalized()) * moved.linear();
          const auto img2 =
              sim::render(cam, W, H, {{moved, target}}, formation, seed * 1000 + f + 500 * step);
          auto t1 = Clock::now();
          const double c1 = thread_cpu_ms();
          const auto tobs = tracker.process(img2);
          const double ms = thread_cpu_ms() - c1;
          if (!tobs.tracked) {
            ++track_fail;
          } else if (step >= 2) {
            track_ms.push_back(ms);
            track_wall.push_back(ms_since(t1));
            ++tracked_frames;
          }
        }
      } catch (const std::exception& e) {
        ++track_fail;
        std::fprintf(stderr, "frame %d: tracking failed: %s\n", f, e.what());
      }
    }

    // OpenCV: findCirclesGrid (default SimpleBlobDetector, symmetric 7×7) + solvePnP.
    {
      cv::Mat m(static_cast<int>(H), static_cast<int>(W), CV_8UC1,
                const_cast<unsigned char*>(img.bitmap));
      std::vector<cv::Point2f> centres;
      auto t2 = Clock::now();
      const double c2 = thread_cpu_ms();
      const bool found = cv::findCirclesGrid(m, cv::Size(target.cols, target.rows), centres,
                                             cv::CALIB_CB_SYMMETRIC_GRID);
      cv::Mat rvec, tvec;
      if (found) cv::solvePnP(grid, centres, K, dist, rvec, tvec, false, cv::SOLVEPNP_ITERATIVE);
      const double ms = thread_cpu_ms() - c2;
      if (found) {
        cv_ms.push_back(ms);
        cv_wall.push_back(ms_since(t2));
        // OpenCV's order is its own (the grid has no cue for it): match each centre to the
        // nearest true centre for the error.
        for (const auto& c : centres) {
          double best = 1e300;
          for (const auto& tp : truth)
            best = std::min(best, std::pow(c.x - tp.get_u(), 2) + std::pow(c.y - tp.get_v(), 2));
          cv_err2.push_back(best);
        }
      } else {
        ++cv_fail;
      }
    }
  }
  auto rms = [](const std::vector<double>& e2) {
    double s = 0;
    for (double v : e2) s += v;
    return e2.empty() ? std::nan("") : std::sqrt(s / e2.size());
  };
  nlohmann::json j;
  j["image_size"] = {W, H};
  j["frames"] = frames;
  j["cold_detect_pose_ms"] = median(cold_ms);
  j["track_pose_ms"] = median(track_ms);
  j["opencv_detect_pose_ms"] = median(cv_ms);
  j["ratio_cold_vs_opencv"] = median(cold_ms) / median(cv_ms);
  j["center_rms_px"] = rms(err2);
  j["render_ms"] = median(render_ms);
  j["opencv_center_rms_px"] = rms(cv_err2);
  j["cold_detect_pose_wall_ms"] = median(cold_wall);
  j["track_pose_wall_ms"] = median(track_wall);
  j["opencv_detect_pose_wall_ms"] = median(cv_wall);
  j["timing"] = "median thread CPU time per frame, one core, OpenCV limited to 1 thread";
  j["cold_failures"] = cold_fail;
  j["track_failures"] = track_fail;
  j["opencv_failures"] = cv_fail;
  j["distance_m"] = {1.5, 2.0};
  j["formation"] = {{"blur_sigma_px", formation.blur_sigma_px},
                    {"noise_sigma_grey", formation.noise_sigma_grey},
                    {"gradient", formation.gradient}};
  return bench::emit("bench_vision", j, args.out_path);
}
