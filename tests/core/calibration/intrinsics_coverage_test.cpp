// Monte Carlo check of calibrate_intrinsics' covariance (σ̂²(JᵀJ)⁻¹ of px, py, u0, v0, kud) on
// rendered circle grids, through the project's pipeline: core/sim renders the board, the centres
// are vision::detect_circle_grid's, the calibration corrects their perspective bias
// (docs/calibration.md "Uncertainty of the intrinsics"). Per draw a camera, a noise level, a blur
// and 6 views at random poses; the true parameters must lie within ±1.96σ in 95 % of the cases
// (pooled over the 5 parameters and the draws: 0.92–0.98) and the NEES eᵀC⁻¹e average 5 within
// its sampling band. Seeded, one thread: the same figures every run.
//
// Two boards: 6×8 circles of 12 mm at 25 mm pitch, far enough apart that no circle's background
// ring reaches a neighbour's window, at 0.5–0.9 px of blur; and bench_intrinsics' 7×9 grid at
// 20 mm pitch, where it does, at 1.0–1.5 px. There a neighbour's blurred edge tilted the ring's
// plane (the grid's outer circles pulled outwards, the focal lengths with them) until the
// neighbours' windows were left out of the ring: coverage 0.657, NEES 16.7 before (the hidden case
// "[.diagnostic]" below splits the error by source; the figures are in the docs).
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "core/calibration/intrinsics.hpp"
#include "core/sim/render.hpp"
#include "core/vision/circle_grid.hpp"
#include "tests/core/calibration/testkit/rendered_boards.hpp"

namespace {

constexpr unsigned kWidth = 640, kHeight = 480;
constexpr int kViews = 6;
using Vector5d = Eigen::Matrix<double, 5, 1>;

// Coverage of ±1.96σ per parameter and the NEES, over draws.
struct Tally {
  int hits[5] = {0, 0, 0, 0, 0};
  int draws = 0;
  double nees_sum = 0;
  void add(const omni::IntrinsicsResult& r, const omni::camera::Intrinsicsd& t) {
    const Vector5d e(r.camera.px - t.px, r.camera.py - t.py, r.camera.u0 - t.u0, r.camera.v0 - t.v0,
                     r.camera.kud - t.kud);
    for (int i = 0; i < 5; ++i) hits[i] += std::abs(e[i]) <= 1.96 * std::sqrt(r.covariance(i, i));
    nees_sum += e.dot(r.covariance.ldlt().solve(e));
    ++draws;
  }
  double pooled() const {
    int h = 0;
    for (int x : hits) h += x;
    return h / (5.0 * draws);
  }
  double nees() const { return nees_sum / draws; }
  void print(const char* what) const {
    std::printf(
        "%-46s %d draws: coverage %.3f (px %.2f py %.2f u0 %.2f v0 %.2f kud %.2f), NEES %.2f\n",
        what, draws, pooled(), hits[0] / double(draws), hits[1] / double(draws),
        hits[2] / double(draws), hits[3] / double(draws), hits[4] / double(draws), nees());
  }
};

// One draw's data: the detected views (centroids) and the true image of every centre, per view.
struct Draw {
  omni::camera::Intrinsicsd truth;
  omni::sim::ImageFormation formation;
  std::vector<omni::IntrinsicsView> views;
  std::vector<std::vector<Eigen::Vector2d>> true_px;
  /// With `noise_free`: the same views rendered without noise (same poses), detected.
  std::vector<omni::IntrinsicsView> noise_free;
};

class Renderer {
 public:
  Renderer(const omni::DotTarget& target, uint64_t seed, double blur_min_px = 0.5,
           double blur_max_px = 0.9)
      : target_(target),
        grid_(omni::testkit::circle_grid_of(target)),
        rng_(seed),
        blur_min_px_(blur_min_px),
        blur_max_px_(blur_max_px) {}

  // A camera, a noise level (1–4 grey), a blur (0.5–0.9 px unless given) and kViews views tilted
  // by 15–50°;
  // a view the detector misses (in either rendering) is left out.
  Draw next(bool noise_free) {
    std::uniform_real_distribution<double> unit(0, 1);
    Draw d;
    d.truth = omni::testkit::random_vga_camera(rng_);
    d.formation.noise_sigma_grey = 1 + 3 * unit(rng_);
    d.formation.blur_sigma_px = blur_min_px_ + (blur_max_px_ - blur_min_px_) * unit(rng_);
    omni::sim::ImageFormation clean = d.formation;
    clean.noise_sigma_grey = 0;
    for (int v = 0; v < kViews; ++v) {
      const double tilt = (15 + 35 * unit(rng_)) * M_PI / 180;
      const omni::Rigid3d pose =
          omni::testkit::draw_board_pose(rng_, d.truth, target_.dots_in_target(),
                                         target_.centre_in_target(), tilt, kWidth, kHeight);
      const uint64_t seed = rng_();
      const omni::sim::PlanarObject object{pose, target_};
      std::vector<Eigen::Vector2d> truth_px;
      for (const vpImagePoint& p : omni::sim::true_dot_centres(d.truth, pose, target_))
        truth_px.emplace_back(p.get_u(), p.get_v());
      omni::IntrinsicsView iv, clean_view;
      if (!detect(omni::sim::render(d.truth, kWidth, kHeight, {object}, d.formation, seed),
                  truth_px, iv))
        continue;
      if (noise_free && (!detect(omni::sim::render(d.truth, kWidth, kHeight, {object}, clean, seed),
                                 truth_px, clean_view) ||
                         clean_view.points != iv.points))
        continue;
      std::vector<Eigen::Vector2d> t;
      for (const Eigen::Vector3d& p : iv.points)
        t.push_back(
            truth_px[static_cast<size_t>(std::lround(p.y() / target_.pitch_m)) * target_.cols +
                     static_cast<size_t>(std::lround(p.x() / target_.pitch_m))]);
      d.views.push_back(iv);
      d.true_px.push_back(t);
      if (noise_free) d.noise_free.push_back(clean_view);
    }
    return d;
  }

  const omni::DotTarget& target() const { return target_; }

 private:
  bool detect(const vpImage<unsigned char>& image, const std::vector<Eigen::Vector2d>& truth_px,
              omni::IntrinsicsView& iv) const {
    omni::vision::CircleGridCentres found;
    try {
      found = omni::vision::detect_circle_grid(image, grid_);
    } catch (const std::exception&) {
      return false;
    }
    iv.name = "view";
    iv.circle_radius_m = 0.5 * grid_.diameter_m;
    for (size_t k : omni::testkit::nearest_labels(found.centres_px, truth_px))
      iv.points.push_back(target_.dot_in_target(static_cast<int>(k) / target_.cols,
                                                static_cast<int>(k) % target_.cols));
    iv.pixels = found.centres_px;
    return true;
  }

  omni::DotTarget target_;
  omni::vision::CircleGrid grid_;
  std::mt19937_64 rng_;
  double blur_min_px_, blur_max_px_;
};

// 120 draws from `renderer`, calibrated; prints the tally as `what`.
void check_coverage(Renderer& renderer, const char* what) {
  // 120 draws: 600 pooled samples, binomial σ of the coverage √(0.95·0.05/600) ≈ 0.009.
  constexpr int kDraws = 120;
  Tally tally;
  double sq_res = 0, sq_true = 0;
  long n_res = 0;
  for (int d = 0; d < kDraws; ++d) {
    const Draw draw = renderer.next(false);
    if (draw.views.size() < 4) continue;
    const omni::IntrinsicsResult r = omni::calibrate_intrinsics(draw.views, kWidth, kHeight);
    tally.add(r, draw.truth);
    // σ̂ (the residuals) against the corrected centres' true error, per coordinate.
    for (size_t v = 0; v < draw.views.size(); ++v)
      for (size_t k = 0; k < draw.true_px[v].size(); ++k) {
        sq_true += (r.corrected_pixels[v][k] - draw.true_px[v][k]).squaredNorm();
        ++n_res;
      }
    sq_res += r.rms_px * r.rms_px * static_cast<double>(r.corrected_pixels.size());
  }
  REQUIRE(tally.draws >= kDraws * 9 / 10);
  tally.print(what);
  std::printf("residual rms %.4f px per point, corrected centres' true error %.4f px per point\n",
              std::sqrt(sq_res / static_cast<double>(tally.draws * kViews)),
              std::sqrt(sq_true / static_cast<double>(n_res)));
  CHECK(tally.pooled() >= 0.92);
  CHECK(tally.pooled() <= 0.98);
  // NEES ~ χ²(5) per draw (variance 10): the mean over the draws has σ = √(10/draws); ±3σ.
  const double band = 3 * std::sqrt(10.0 / tally.draws);
  CHECK(tally.nees() > 5 - band);
  CHECK(tally.nees() < 5 + band);
}

}  // namespace

TEST_CASE("intrinsics covariance covers the truth on rendered circle grids", "[slow]") {
  Renderer renderer(omni::testkit::plain_circle_grid(6, 8, 0.025, 0.012), 20261224);
  check_coverage(renderer, "25 mm pitch, 0.5-0.9 px blur");
}

// Measured: coverage 0.925, NEES 5.55 (before the neighbours' windows were left out of the
// ring: 0.657, 16.7; the 25 mm case above: the same coverage, NEES 5.31 before, 5.30 after).
TEST_CASE("intrinsics covariance covers the truth on close circles at 1.0-1.5 px of blur",
          "[slow]") {
  Renderer renderer(omni::testkit::plain_circle_grid(7, 9, 0.02, 0.012), 20261224, 1.0, 1.5);
  check_coverage(renderer, "20 mm pitch, 1.0-1.5 px blur");
}

// Where the coverage goes on bench_intrinsics' 7×9 grid at 20 mm pitch: each draw is rendered
// with and without noise (same poses) and calibrated from synthetic centres, each the truth plus
//   iid      Gaussian noise of the measured σ (the covariance's own assumption);
//   bias     the noise-free pipeline's centre error (what the correction leaves) plus iid noise;
//   random   the measured centre minus the noise-free one (the noise's effect, as measured);
//   signs    the same with a random sign per centre (kills correlation between centres);
//   rotated  the same turned by a random angle per centre (kills the shape of each centre's
//            noise, keeps its size).
// Prints the coverage of each and the correlation of neighbouring centres' random parts.
TEST_CASE("intrinsics covariance: where the coverage goes", "[.diagnostic]") {
  const double pitch = 0.02;
  Renderer renderer(omni::testkit::plain_circle_grid(7, 9, pitch, 0.012), 20261224);
  const omni::DotTarget& target = renderer.target();
  std::mt19937_64 nrng(7);
  std::normal_distribution<double> normal(0, 1);
  std::uniform_real_distribution<double> unit(0, 1);
  Tally measured, iid, bias, random, signs, rotated;
  double bias_sq = 0, random_sq = 0, var = 0, along_row = 0, along_col = 0;
  long n = 0, n_row = 0, n_col = 0;
  for (int d = 0; d < 60; ++d) {
    const Draw draw = renderer.next(true);
    if (draw.views.size() < 4) continue;
    const auto rm = omni::calibrate_intrinsics(draw.views, kWidth, kHeight);
    const auto r0 = omni::calibrate_intrinsics(draw.noise_free, kWidth, kHeight);
    measured.add(rm, draw.truth);
    double sq = 0;
    long ns = 0;
    for (size_t v = 0; v < draw.views.size(); ++v)
      for (size_t k = 0; k < draw.true_px[v].size(); ++k) {
        sq += (rm.corrected_pixels[v][k] - r0.corrected_pixels[v][k]).squaredNorm();
        ++ns;
      }
    const double sigma = std::sqrt(sq / (2.0 * ns));
    std::vector<omni::IntrinsicsView> vi = draw.views, vb = vi, vr = vi, vs = vi, vt = vi;
    for (size_t v = 0; v < draw.views.size(); ++v) {
      for (auto* views : {&vi, &vb, &vr, &vs, &vt}) (*views)[v].circle_radius_m = 0;
      std::vector<Eigen::Vector2d> grid_random(target.num_dots(), Eigen::Vector2d::Zero());
      for (size_t k = 0; k < draw.true_px[v].size(); ++k) {
        const Eigen::Vector2d& t = draw.true_px[v][k];
        const Eigen::Vector2d b = r0.corrected_pixels[v][k] - t;
        const Eigen::Vector2d w = rm.corrected_pixels[v][k] - r0.corrected_pixels[v][k];
        const Eigen::Vector2d g(sigma * normal(nrng), sigma * normal(nrng));
        vi[v].pixels[k] = t + g;
        vb[v].pixels[k] = t + b + g;
        vr[v].pixels[k] = t + w;
        vs[v].pixels[k] = t + (unit(nrng) < 0.5 ? w : Eigen::Vector2d(-w));
        vt[v].pixels[k] = t + Eigen::Rotation2Dd(2 * M_PI * unit(nrng)) * w;
        bias_sq += b.squaredNorm();
        random_sq += w.squaredNorm();
        ++n;
        const Eigen::Vector3d& p = draw.views[v].points[k];
        grid_random[std::lround(p.y() / pitch) * target.cols + std::lround(p.x() / pitch)] = w;
      }
      // Correlation of the coordinate along the line joining two neighbours.
      for (int row = 0; row < target.rows; ++row)
        for (int col = 0; col < target.cols; ++col) {
          const Eigen::Vector2d& a = grid_random[row * target.cols + col];
          var += a.squaredNorm() / 2;
          if (col + 1 < target.cols) {
            along_row += a.x() * grid_random[row * target.cols + col + 1].x();
            ++n_row;
          }
          if (row + 1 < target.rows) {
            along_col += a.y() * grid_random[(row + 1) * target.cols + col].y();
            ++n_col;
          }
        }
    }
    iid.add(omni::calibrate_intrinsics(vi, kWidth, kHeight), draw.truth);
    bias.add(omni::calibrate_intrinsics(vb, kWidth, kHeight), draw.truth);
    random.add(omni::calibrate_intrinsics(vr, kWidth, kHeight), draw.truth);
    signs.add(omni::calibrate_intrinsics(vs, kWidth, kHeight), draw.truth);
    rotated.add(omni::calibrate_intrinsics(vt, kWidth, kHeight), draw.truth);
  }
  measured.print("20 mm pitch, pipeline");
  iid.print("truth + iid noise of the measured sigma");
  bias.print("truth + noise-free centre error + iid noise");
  random.print("truth + measured random part");
  signs.print("truth + random part, random sign per centre");
  rotated.print("truth + random part, turned at random");
  const long cells = n_row / (target.cols - 1) * target.cols;
  std::printf(
      "per coordinate: noise-free centre error %.4f px, random part %.4f px; neighbours' "
      "correlation along the row %.3f, along the column %.3f\n",
      std::sqrt(bias_sq / (2.0 * n)), std::sqrt(random_sq / (2.0 * n)),
      along_row / n_row / (var / cells), along_col / n_col / (var / cells));
}
