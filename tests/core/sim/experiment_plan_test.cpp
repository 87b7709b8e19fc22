// The experiments' geometry, checked without rendering: distances, visibility, coverage, readings.
#include <catch2/catch.hpp>
#include <cmath>
#include <map>
#include <set>

#include "core/common/error.hpp"
#include "core/sim/experiment_plan.hpp"
#include "core/sim/visibility.hpp"

using omni::sim::PlannedFrame;
using omni::sim::PlanOptions;

namespace {

constexpr double kDeg = M_PI / 180.0;

const omni::sim::Rig& rig() {
  static const omni::sim::Rig r = omni::sim::load_default_rig();
  return r;
}

std::vector<PlannedFrame> plan(const std::string& name, double step_deg = 1.0, uint64_t seed = 3) {
  PlanOptions o;
  o.experiment = name;
  o.step_deg = step_deg;
  o.seed = seed;
  return omni::sim::plan_experiment(rig(), o);
}

// Every dot of every target of a main-camera frame is inside the image.
void require_target_in_view(const std::vector<PlannedFrame>& frames) {
  for (const PlannedFrame& f : frames) {
    INFO("step " << f.step << " " << f.tag);
    REQUIRE(f.camera == "main");
    REQUIRE(f.objects.size() == 1);
    const auto& t = std::get<omni::DotTarget>(f.objects[0].pattern);
    CHECK(omni::sim::all_dots_in_image(rig().main.intrinsics, rig().main.width_px,
                                       rig().main.height_px, f.objects[0].cam_from_object, t));
    CHECK(f.objects[0].fully_in_view);
    // Consistency of the stored truth: the camera pose composes to the object's pose.
    CHECK(f.ref_from_cam.isApprox(rig().stage.ref_from_cam(f.pan_true_rad, f.tilt_true_rad)));
  }
}

}  // namespace

TEST_CASE("T2: rail distances between true positions equal the seed's", "[sim][plan]") {
  const auto frames = plan("T2");
  REQUIRE(frames.size() == omni::sim::rail_distances_m().size());
  const Eigen::Vector3d p0 = frames[0].objects[0].reference_point_in_ref_m;
  for (size_t k = 0; k < frames.size(); ++k) {
    const Eigen::Vector3d pk = frames[k].objects[0].reference_point_in_ref_m;
    CHECK(std::abs((pk - p0).norm() - omni::sim::rail_distances_m()[k]) < 1e-9);
    // The target keeps its orientation along the rail (in R).
    const omni::Rigid3d ref_from_target =
        frames[k].ref_from_cam * frames[k].objects[0].cam_from_object;
    const omni::Rigid3d ref_from_target0 =
        frames[0].ref_from_cam * frames[0].objects[0].cam_from_object;
    CHECK((ref_from_target.linear() - ref_from_target0.linear()).norm() < 1e-9);
    CHECK(std::abs(pk.y() - 0.1) < 1e-12);  // 0.1 m below the camera
  }
  // The rail's midpoint is 1.5 m ahead.
  const Eigen::Vector3d mid = 0.5 * (frames.front().objects[0].reference_point_in_ref_m +
                                     frames.back().objects[0].reference_point_in_ref_m);
  CHECK(std::abs(mid.z() - 1.5) < 1e-12);
  require_target_in_view(frames);
}

TEST_CASE("R29: 29 positions all around, tilt within ±45°, target in view", "[sim][plan]") {
  const auto frames = plan("R29");
  REQUIRE(frames.size() == 29);
  require_target_in_view(frames);
  std::set<int> sectors;  // 30° pan sectors of the target's direction from the station
  double max_abs_tilt = 0;
  for (const PlannedFrame& f : frames) {
    const Eigen::Vector3d p = f.objects[0].reference_point_in_ref_m;
    sectors.insert(static_cast<int>(std::floor((std::atan2(p.x(), p.z()) + M_PI) / (30 * kDeg))));
    max_abs_tilt = std::max(max_abs_tilt, std::abs(f.tilt_true_rad));
    CHECK(omni::sim::obliquity_rad(f.objects[0].cam_from_object) < 25 * kDeg);
    CHECK(p.norm() < 2.0);  // inside a 4 m room around the station
  }
  CHECK(sectors.size() == 12);  // the whole 360° of pan
  CHECK(max_abs_tilt > 40 * kDeg);
  CHECK(max_abs_tilt < 47 * kDeg);
}

TEST_CASE("V7: 5 lengths in 7 orientations, longest >= 2/3 room diagonal", "[sim][plan]") {
  const auto frames = plan("V7");
  REQUIRE(frames.size() == 70);
  require_target_in_view(frames);
  const double room_diagonal = std::sqrt(4.0 * 4.0 + 4.0 * 4.0 + 2.4 * 2.4);
  double longest = 0;
  int opposite_in_pan = 0;
  for (size_t k = 0; k < frames.size(); k += 2) {
    const Eigen::Vector3d a = frames[k].objects[0].reference_point_in_ref_m;
    const Eigen::Vector3d b = frames[k + 1].objects[0].reference_point_in_ref_m;
    longest = std::max(longest, (a - b).norm());
    const double dpan =
        std::abs(std::remainder(std::atan2(a.x(), a.z()) - std::atan2(b.x(), b.z()), 2 * M_PI));
    if (dpan > 170 * kDeg) ++opposite_in_pan;
  }
  CHECK(longest >= 2.0 / 3.0 * room_diagonal);
  CHECK(opposite_in_pan >= 10);
}

TEST_CASE("calib-outside: the aux cameras see the board through both 360° sweeps", "[sim][plan]") {
  const double step = 2.0;
  const auto frames = plan("calib-outside", step);
  std::map<int, std::set<std::string>> axis1, axis2;  // step -> cameras seeing the board
  std::map<int, double> angle_of_step;
  int link = 0;
  for (const PlannedFrame& f : frames) {
    if (f.tag == "axis1") {
      axis1[f.step].insert(f.camera);
      CHECK(f.tilt_true_rad == 0.0);
    } else if (f.tag == "axis2") {
      axis2[f.step].insert(f.camera);
      CHECK(f.pan_true_rad == 0.0);
    } else {
      REQUIRE(f.tag == "link");
      ++link;
      CHECK(f.pan_true_rad == 0.0);
      CHECK(f.tilt_true_rad == 0.0);
      REQUIRE(f.objects.size() == 1);
      CHECK(f.objects[0].name == rig().link_target);
      CHECK(f.objects[0].fully_in_view);
    }
    if (f.tag != "link") {
      REQUIRE(f.objects.size() == 1);
      CHECK(f.objects[0].name == "board");
      CHECK(f.camera != "main");
    }
  }
  const int n = static_cast<int>(360 / step);
  CHECK(axis1.size() == static_cast<size_t>(n));  // every pan step has a view
  CHECK(axis2.size() == static_cast<size_t>(n));  // every tilt step has a view
  CHECK(link == 2);
  // Adjacent aux cameras share views (the seed's chaining into aux1).
  std::set<std::pair<std::string, std::string>> pairs;
  for (const auto& [s, cams] : axis1) {
    for (const auto& a : cams)
      for (const auto& b : cams)
        if (a < b) pairs.insert({a, b});
  }
  CHECK(pairs.count({"aux1", "aux2"}) == 1);
  CHECK(pairs.count({"aux2", "aux3"}) == 1);
  CHECK(pairs.count({"aux3", "aux4"}) == 1);
  CHECK(pairs.count({"aux1", "aux4"}) == 1);
  size_t views = 0;
  for (const auto& [s, cams] : axis1) views += cams.size();
  INFO("pan sweep views per step " << double(views) / n);
  CHECK(views >= static_cast<size_t>(n));
}

TEST_CASE("calib-inside: every frame sees a static target completely", "[sim][plan]") {
  const auto frames = plan("calib-inside");
  REQUIRE(frames.size() == 15 * rig().static_targets.size());
  std::map<std::string, int> full_views;
  for (const PlannedFrame& f : frames) {
    int full = 0;
    for (const auto& o : f.objects) {
      if (o.fully_in_view) {
        ++full;
        ++full_views[o.name];
      }
    }
    INFO("frame of " << f.tag << " at step " << f.step);
    CHECK(full >= 1);
  }
  for (const auto& t : rig().static_targets) CHECK(full_views[t.name] >= 10);
}

TEST_CASE("encoder readings follow the encoder model, noise and quantisation", "[sim][plan]") {
  const auto frames = plan("calib-outside", 2.0);
  const omni::sim::EncoderNoise& noise = rig().pan_noise;
  std::set<int> seen;
  double sum = 0, sum2 = 0;
  int n = 0;
  for (const PlannedFrame& f : frames) {
    if (!seen.insert(f.step).second) continue;
    // quantised to the resolution
    const double q = f.pan_reading_rad / noise.resolution_rad;
    CHECK(std::abs(q - std::round(q)) < 1e-6);
    const double e = f.pan_reading_rad - rig().stage.encoder1.reading_from_true(f.pan_true_rad);
    sum += e;
    sum2 += e * e;
    ++n;
  }
  REQUIRE(n > 100);
  // reading − model⁻¹(true) = noise + quantisation: zero mean, variance σ² + res²/12.
  const double var =
      noise.sigma_rad * noise.sigma_rad + noise.resolution_rad * noise.resolution_rad / 12;
  const double mean = sum / n;
  const double sd = std::sqrt(sum2 / n - mean * mean);
  CHECK(std::abs(mean) < 4 * std::sqrt(var / n));
  CHECK(sd > std::sqrt(var) * (1 - 4 / std::sqrt(2.0 * n)));
  CHECK(sd < std::sqrt(var) * (1 + 4 / std::sqrt(2.0 * n)));
  // The systematic error is really there: the model differs from the identity by > 5σ somewhere.
  double max_model_error = 0;
  for (int k = 0; k < 360; ++k) {
    max_model_error = std::max(max_model_error, std::abs(rig().stage.encoder1.error_at(k * kDeg)));
  }
  CHECK(max_model_error > 5 * noise.sigma_rad);
}

TEST_CASE("plans are deterministic from the seed", "[sim][plan]") {
  const auto a = plan("T2", 1.0, 11), b = plan("T2", 1.0, 11), c = plan("T2", 1.0, 12);
  bool differs = false;
  for (size_t k = 0; k < a.size(); ++k) {
    CHECK(a[k].pan_reading_rad == b[k].pan_reading_rad);
    CHECK(a[k].tilt_reading_rad == b[k].tilt_reading_rad);
    differs = differs || a[k].pan_reading_rad != c[k].pan_reading_rad;
  }
  CHECK(differs);
}

TEST_CASE("bad plan options are refused", "[sim][plan]") {
  CHECK_THROWS_AS(plan("T3"), omni::InvalidArgument);
  CHECK_THROWS_AS(plan("calib-outside", 7.0), omni::InvalidArgument);
  CHECK_THROWS_AS(plan("calib-outside", 0.0), omni::InvalidArgument);
  CHECK_THROWS_AS(plan("calib-outside", -1.0), omni::InvalidArgument);
}
