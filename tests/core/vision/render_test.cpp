// The renderer's fidelity, judged on its pixels against independent geometry: the intensity
// centroid of a rendered dot equals the area centroid of the dot's exact image (a densely sampled
// polygon through the forward camera model), the dark area equals the polygon's area, and the
// output is deterministic from the seed.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "core/common/error.hpp"
#include "core/sim/render.hpp"

using omni::DotTarget;
using omni::Rigid3d;
using namespace omni::sim;

namespace {

omni::camera::Intrinsicsd paper_camera() {
  return omni::camera::Intrinsicsd{7272.7, 7272.7, 1299.3, 969.6, 0.08, -0.0799};
}

Rigid3d pose(double z_m, double rx_rad, double ry_rad, double x_m = 0.0, double y_m = 0.0) {
  Rigid3d t = Rigid3d::Identity();
  t.linear() = (Eigen::AngleAxisd(ry_rad, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(rx_rad, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  t.translation() = Eigen::Vector3d(x_m, y_m, z_m);
  return t;
}

// Area and centroid [px] of the exact image of dot (r, c): polygon of 4000 projected rim points.
void exact_dot_image(const omni::camera::Intrinsicsd& cam, const Rigid3d& cam_from_target,
                     const DotTarget& t, int r, int c, double& area, Eigen::Vector2d& centroid,
                     Eigen::Vector2d& lo, Eigen::Vector2d& hi) {
  const int n = 4000;
  const double rad = 0.5 * t.diameter_m(r, c);
  std::vector<Eigen::Vector2d> p(n);
  for (int k = 0; k < n; ++k) {
    const double a = 2 * M_PI * k / n;
    const Eigen::Vector3d q =
        t.dot_in_target(r, c) + rad * Eigen::Vector3d(std::cos(a), std::sin(a), 0);
    const vpImagePoint ip = project_point(cam, cam_from_target * q);
    p[k] = {ip.get_u(), ip.get_v()};
  }
  double a2 = 0, cx = 0, cy = 0;
  lo = hi = p[0];
  for (int k = 0; k < n; ++k) {
    lo = lo.cwiseMin(p[k]);
    hi = hi.cwiseMax(p[k]);
    const auto& p0 = p[k];
    const auto& p1 = p[(k + 1) % n];
    const double cr = p0.x() * p1.y() - p1.x() * p0.y();
    a2 += cr;
    cx += (p0.x() + p1.x()) * cr;
    cy += (p0.y() + p1.y()) * cr;
  }
  area = std::abs(0.5 * a2);
  centroid = {cx / (3 * a2), cy / (3 * a2)};
}

// Dark-weighted centroid and dark area of the window [lo - pad, hi + pad] (pixel box).
void measured_dot(const vpImage<unsigned char>& img, const Eigen::Vector2d& lo,
                  const Eigen::Vector2d& hi, int pad, double white, double black, double& area,
                  Eigen::Vector2d& centroid, int& window_px) {
  double s = 0, su = 0, sv = 0;
  const int u0 = static_cast<int>(std::floor(lo.x())) - pad;
  const int v0 = static_cast<int>(std::floor(lo.y())) - pad;
  const int u1 = static_cast<int>(std::ceil(hi.x())) + pad;
  const int v1 = static_cast<int>(std::ceil(hi.y())) + pad;
  REQUIRE(u0 >= 0);
  REQUIRE(v0 >= 0);
  REQUIRE(u1 < static_cast<int>(img.getWidth()));
  REQUIRE(v1 < static_cast<int>(img.getHeight()));
  window_px = (u1 - u0 + 1) * (v1 - v0 + 1);
  for (int v = v0; v <= v1; ++v)
    for (int u = u0; u <= u1; ++u) {
      const double w = (white - img[v][u]) / (white - black);
      s += w;
      su += w * u;
      sv += w * v;
    }
  area = s;
  centroid = {su / s, sv / s};
}

}  // namespace

TEST_CASE("rendered dot centroid matches the exact image's area centroid", "[render]") {
  const auto cam = paper_camera();
  DotTarget t;
  ImageFormation f;
  f.noise_sigma_grey = 0;
  f.gradient = 0;
  // Blur keeps the centroid; it is on so that the test also covers the blur's normalisation.
  f.blur_sigma_px = GENERATE(0.0, 0.6);
  struct Case {
    double z, rx, ry, x, y;
  };
  // Near and far, frontal and 60° oblique, near the image corner (strong distortion).
  const Case cases[] = {{0.4, 0.0, 0.0, -0.045, -0.045},
                        {1.5, 0.0, 0.0, 0.0, 0.0},
                        {1.0, 1.0472, 0.0, 0.0, 0.0},
                        {1.0, 0.5, -0.8, 0.04, 0.02}};
  for (const auto& cs : cases) {
    const Rigid3d cam_from_target = pose(cs.z, cs.rx, cs.ry, cs.x, cs.y);
    // Render with a white board and integer-valued greys; no quantisation bias beyond ±0.5 grey.
    const auto img = render(cam, 2592, 1944, {{cam_from_target, t}}, f, 1);
    INFO("z " << cs.z << " rx " << cs.rx << " ry " << cs.ry << " blur " << f.blur_sigma_px);
    double max_err = 0;
    for (int r = 0; r < t.rows; r += 3)
      for (int c = 0; c < t.cols; c += 3) {
        double a_true, a_meas;
        Eigen::Vector2d c_true, c_meas, lo, hi;
        int window_px = 0;
        exact_dot_image(cam, cam_from_target, t, r, c, a_true, c_true, lo, hi);
        measured_dot(img, lo, hi, 3, f.white, f.black, a_meas, c_meas, window_px);
        max_err = std::max(max_err, (c_meas - c_true).norm());
        // Dark area: exact up to the edge pixels' 8-bit rounding (±0.5 grey of 200 each, random
        // sign) and the edge's curvature within a pixel.
        const double edge_px = 2 * M_PI * std::sqrt(a_true / M_PI) * 3;
        CHECK(std::abs(a_meas - a_true) < 5 * std::sqrt(edge_px) * 0.5 / 200.0 + 1e-3 * a_true);
      }
    // Rounding to 8 bits moves a centroid by ~0.3/200·√(edge px)·radius/area px; 0.01 px is a
    // fraction of the 0.02 px the detector must reach.
    CHECK(max_err < 0.01);
  }
}

// The blur is the lens's: it acts on the image before the pixels integrate it, so a blurred edge
// is the step convolved with the Gaussian and the pixel's square. The reference is the same scene
// rendered without blur at 8× the resolution (each fine pixel's own footprint 1/64 of a pixel),
// blurred there by the Gaussian (σ·8 fine pixels: sampled that finely it is the continuous one)
// and averaged over each pixel's 8×8 fine pixels. Blurring the rendered pixels instead (the
// renderer before 2026-12-24) made a 0.6 px blur's edge the pixel's square convolved with spikes
// one pixel apart (the Gaussian sampled at whole pixels: 1, 0.25, 0.004): measured against this
// reference 2.90 grey rms on the dots' edges, 11.8 at most, and dot centroids 0.0018 px rms apart;
// now 0.33 grey rms (the 8-bit rounding alone is 0.29), 1.04 at most, centroids 0.0011 px (mostly
// the rounding). At 1.2 px the sampled Gaussian was already close: 0.54 grey rms then and now
// (3.1 at most now: the rim's curvature beyond first order, σ/R = 0.2 on these 6 px dots).
TEST_CASE("the blur acts before the pixels integrate: rendered = supersampled reference",
          "[render][blur]") {
  const omni::camera::Intrinsicsd cam{800, 800, 320, 240, -0.08, 0.0};
  DotTarget t;
  ImageFormation f;
  f.noise_sigma_grey = 0;
  f.gradient = 0;
  const double blur = GENERATE(0.6, 1.2);
  f.blur_sigma_px = blur;
  const Rigid3d cam_from_target = pose(0.32, 0.7, 0.3, -0.045, -0.045);
  const std::vector<PlanarObject> scene{{cam_from_target, t}};
  const auto img = render(cam, 640, 480, scene, f, 1);
  constexpr int S = 8;
  omni::camera::Intrinsicsd fine = cam;
  fine.px *= S;
  fine.py *= S;
  fine.u0 = S * cam.u0 + 0.5 * (S - 1);  // fine pixel centres 0..S−1 average to the pixel's
  fine.v0 = S * cam.v0 + 0.5 * (S - 1);
  ImageFormation sharp = f;
  sharp.blur_sigma_px = 0;
  const auto big = render(fine, 640 * S, 480 * S, scene, sharp, 1);
  // The dots' windows, and the region of the fine image they need.
  const int pad = 3 + static_cast<int>(std::ceil(4 * blur));
  struct Window {
    int u0, v0, u1, v1;
  };
  std::vector<Window> windows;
  Window all{640, 480, -1, -1};
  for (int r = 0; r < t.rows; ++r)
    for (int c = 0; c < t.cols; ++c) {
      double area;
      Eigen::Vector2d centroid, lo, hi;
      exact_dot_image(cam, cam_from_target, t, r, c, area, centroid, lo, hi);
      const Window w{static_cast<int>(lo.x()) - pad, static_cast<int>(lo.y()) - pad,
                     static_cast<int>(hi.x()) + pad, static_cast<int>(hi.y()) + pad};
      REQUIRE((w.u0 >= 0 && w.v0 >= 0 && w.u1 < 640 && w.v1 < 480));
      windows.push_back(w);
      all = {std::min(all.u0, w.u0), std::min(all.v0, w.v0), std::max(all.u1, w.u1),
             std::max(all.v1, w.v1)};
    }
  const double sg = blur * S;
  const int rad = static_cast<int>(std::ceil(5 * sg));
  std::vector<double> k(2 * rad + 1);
  double ks = 0;
  for (int i = -rad; i <= rad; ++i) ks += k[i + rad] = std::exp(-0.5 * i * i / (sg * sg));
  for (double& x : k) x /= ks;
  const int W = 640 * S, H = 480 * S;
  const int fu0 = all.u0 * S, fu1 = all.u1 * S + S - 1, fv0 = all.v0 * S, fv1 = all.v1 * S + S - 1;
  const int bw = fu1 - fu0 + 1;
  // Rows blurred over the region's rows ± the kernel, then columns over the region.
  std::vector<float> rows(static_cast<size_t>(bw) * (fv1 - fv0 + 1 + 2 * rad));
  for (int v = fv0 - rad; v <= fv1 + rad; ++v)
    for (int u = fu0; u <= fu1; ++u) {
      const int vv = std::clamp(v, 0, H - 1);
      double acc = 0;
      for (int i = -rad; i <= rad; ++i) acc += k[i + rad] * big[vv][std::clamp(u + i, 0, W - 1)];
      rows[static_cast<size_t>(v - fv0 + rad) * bw + (u - fu0)] = static_cast<float>(acc);
    }
  auto reference = [&](int u, int v) {
    double acc = 0;
    for (int j = 0; j < S; ++j)
      for (int i = 0; i < S; ++i) {
        const int fu = u * S + i, fv = v * S + j;
        double col = 0;
        for (int m = -rad; m <= rad; ++m)
          col += k[m + rad] * rows[static_cast<size_t>(fv + m - fv0 + rad) * bw + (fu - fu0)];
        acc += col;
      }
    return acc / (S * S);
  };
  double worst_grey = 0, worst_centroid = 0, sq_centroid = 0, sq_grey = 0;
  int edge_pixels = 0;
  for (const Window& w : windows) {
    double s0 = 0, su0 = 0, sv0 = 0, s1 = 0, su1 = 0, sv1 = 0;
    for (int v = w.v0; v <= w.v1; ++v)
      for (int u = w.u0; u <= w.u1; ++u) {
        const double ref = reference(u, v);
        const double diff = img[v][u] - ref;
        worst_grey = std::max(worst_grey, std::abs(diff));
        if (ref > f.black + 1 && ref < f.white - 1) {  // on an edge
          sq_grey += diff * diff;
          ++edge_pixels;
        }
        const double w0 = f.white - ref, w1 = f.white - img[v][u];
        s0 += w0;
        su0 += w0 * u;
        sv0 += w0 * v;
        s1 += w1;
        su1 += w1 * u;
        sv1 += w1 * v;
      }
    const double dc = std::hypot(su1 / s1 - su0 / s0, sv1 / s1 - sv0 / s0);
    worst_centroid = std::max(worst_centroid, dc);
    sq_centroid += dc * dc;
  }
  const double rms_grey = std::sqrt(sq_grey / edge_pixels);
  const double rms_centroid = std::sqrt(sq_centroid / windows.size());
  WARN("blur " << blur << " px: difference from the reference on the edges " << rms_grey
               << " grey rms, " << worst_grey << " at most; dot centroids " << rms_centroid
               << " px rms apart, " << worst_centroid << " at most");
  if (blur < 1.0) {
    CHECK(rms_grey < 0.6);
    CHECK(worst_grey < 2.0);
  } else {
    CHECK(rms_grey < 0.8);
    CHECK(worst_grey < 4.0);
  }
  CHECK(rms_centroid < 0.003);
}

TEST_CASE("render is deterministic from the seed and the noise has the asked sigma", "[render]") {
  const auto cam = paper_camera();
  ImageFormation f;
  f.gradient = 0;
  f.blur_sigma_px = 0;
  const auto a = render(cam, 640, 480, {}, f, 7);
  const auto b = render(cam, 640, 480, {}, f, 7);
  const auto c = render(cam, 640, 480, {}, f, 8);
  auto same = [](const vpImage<unsigned char>& x, const vpImage<unsigned char>& y) {
    return std::equal(x.bitmap, x.bitmap + x.getSize(), y.bitmap);
  };
  CHECK(same(a, b));
  CHECK(!same(a, c));
  double s = 0, s2 = 0;
  const double n = 640.0 * 480.0;
  for (unsigned i = 0; i < a.getSize(); ++i) {
    const double d = a.bitmap[i] - f.background;
    s += d;
    s2 += d * d;
  }
  const double mean = s / n;
  const double sd = std::sqrt(s2 / n - mean * mean);
  // Gaussian σ = 2 plus rounding's uniform variance 1/12; the standard error of σ is σ/√(2n).
  const double expected = std::sqrt(4.0 + 1.0 / 12.0);
  CHECK(std::abs(mean) < 5 * 2.0 / std::sqrt(n));
  CHECK(std::abs(sd - expected) < 5 * expected / std::sqrt(2 * n));
}

TEST_CASE("illumination gradient spans the asked fraction corner to corner", "[render]") {
  const auto cam = paper_camera();
  ImageFormation f;
  f.noise_sigma_grey = 0;
  f.background = 200;
  f.gradient = 0.15;
  const auto img = render(cam, 300, 200, {}, f, 1);
  CHECK(img[0][0] == static_cast<int>(std::lround(200 * (1 - 0.075))));
  CHECK(img[199][299] == static_cast<int>(std::lround(200 * (1 + 0.075))));
}

TEST_CASE("render rejects bad input with InvalidArgument", "[render]") {
  const auto cam = paper_camera();
  ImageFormation f;
  CHECK_THROWS_AS(render(cam, 0, 10, {}, f, 1), omni::InvalidArgument);
  f.noise_sigma_grey = -1;
  CHECK_THROWS_AS(render(cam, 10, 10, {}, f, 1), omni::InvalidArgument);
  f = ImageFormation{};
  f.white = 300;
  CHECK_THROWS_AS(render(cam, 10, 10, {}, f, 1), omni::InvalidArgument);
  CHECK_THROWS_AS(project_point(cam, Eigen::Vector3d(0, 0, -1)), omni::InvalidArgument);
}

TEST_CASE("a target behind the camera or out of view draws nothing", "[render]") {
  const auto cam = paper_camera();
  ImageFormation f;
  f.noise_sigma_grey = 0;
  f.gradient = 0;
  const auto img = render(
      cam, 200, 100, {{pose(-1.0, 0, 0), DotTarget{}}, {pose(1.0, 0, 0, 5.0), DotTarget{}}}, f, 1);
  for (unsigned i = 0; i < img.getSize(); ++i) REQUIRE(img.bitmap[i] == f.background);
}
