// Analytic anti-aliased rendering of planar objects (see render.hpp, docs/vision.md "Renderer").
#include "core/sim/render.hpp"

#include <Eigen/LU>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <utility>

#include "core/common/error.hpp"
#include "core/sim/render_noise.hpp"

namespace omni::sim {
namespace {

// Pixel → object plane. b = (H⁻¹·(x, y, 1)) dehomogenised, H = [r1 r2 t] of cam_from_object.
struct PlaneMap {
  const camera::Intrinsicsd* cam;
  Eigen::Matrix3d h_inv;
  bool valid = false;
  double blur_px = 0;  ///< the optics' Gaussian blur σ [px], applied with the pixel's footprint
  PlaneMap(const camera::Intrinsicsd& c, const Rigid3d& cam_from_object, double blur_sigma_px = 0)
      : cam(&c), blur_px(blur_sigma_px) {
    Eigen::Matrix3d h;
    h.col(0) = cam_from_object.linear().col(0);
    h.col(1) = cam_from_object.linear().col(1);
    h.col(2) = cam_from_object.translation();
    const double det = h.determinant();
    if (std::abs(det) > 1e-15) {
      h_inv = h.inverse();
      valid = true;
    }
  }
  // Returns false if the pixel's ray misses the plane in front of the camera, or the pixel is the
  // image of no ray (beyond the model's monotonic radius).
  bool operator()(double u, double v, double& bx, double& by) const {
    const Eigen::Vector2d xy = cam->normalised_from_pixel(Eigen::Vector2d(u, v));
    const double x = xy.x(), y = xy.y();
    if (!(std::isfinite(x) && std::isfinite(y))) return false;
    const double w = h_inv(2, 0) * x + h_inv(2, 1) * y + h_inv(2, 2);
    if (w <= 1e-12) return false;
    bx = (h_inv(0, 0) * x + h_inv(0, 1) * y + h_inv(0, 2)) / w;
    by = (h_inv(1, 0) * x + h_inv(1, 1) * y + h_inv(1, 2)) / w;
    return true;
  }
  // K = ∂b/∂(u, v) at the pixel centre, in closed form: ∂b/∂(x, y) of the homography times the
  // inverse of the camera model's ∂(u, v)/∂(x, y) (one inverse of the model per pixel; central
  // differences over the pixel took four, most of the time of a frame with many edges, and differ
  // from it only at second order).
  bool jacobian(double u, double v, Eigen::Matrix2d& k) const {
    const Eigen::Vector2d xy = cam->normalised_from_pixel(Eigen::Vector2d(u, v));
    if (!(std::isfinite(xy.x()) && std::isfinite(xy.y()))) return false;
    const double w = h_inv(2, 0) * xy.x() + h_inv(2, 1) * xy.y() + h_inv(2, 2);
    if (w <= 1e-12) return false;
    const double bx = (h_inv(0, 0) * xy.x() + h_inv(0, 1) * xy.y() + h_inv(0, 2)) / w;
    const double by = (h_inv(1, 0) * xy.x() + h_inv(1, 1) * xy.y() + h_inv(1, 2)) / w;
    Eigen::Matrix2d db_dxy;
    db_dxy << (h_inv(0, 0) - bx * h_inv(2, 0)) / w, (h_inv(0, 1) - bx * h_inv(2, 1)) / w,
        (h_inv(1, 0) - by * h_inv(2, 0)) / w, (h_inv(1, 1) - by * h_inv(2, 1)) / w;
    Eigen::Matrix<double, 2, 3> d_uv;
    cam->project(Eigen::Vector3d(xy.x(), xy.y(), 1.0), &d_uv);
    const Eigen::Matrix2d duv_dxy = d_uv.leftCols<2>();
    if (!(std::abs(duv_dxy.determinant()) > 0)) return false;
    k = db_dxy * duv_dxy.inverse();
    return true;
  }
};

// Area of the unit pixel square on the inner side of a straight edge: the CDF at `d` of the sum of
// two uniforms of widths A = |m_u|, B = |m_v| (a trapezoid). m = Kᵀ·n_b, d = signed distance to the
// edge in object units (positive inside). Exact for a straight edge and an affine pixel footprint.
double box_coverage(double d, double mu, double mv) {
  double a = std::abs(mu);
  double b = std::abs(mv);
  if (a < b) std::swap(a, b);
  if (a < 1e-300) return d > 0.0 ? 1.0 : 0.0;
  const double h1 = 0.5 * (a + b);
  const double h0 = 0.5 * (a - b);
  if (d <= -h1) return 0.0;
  if (d >= h1) return 1.0;
  if (std::abs(d) <= h0) return 0.5 + d / a;
  if (d > 0.0) return 1.0 - (h1 - d) * (h1 - d) / (2.0 * a * b);
  return (h1 + d) * (h1 + d) / (2.0 * a * b);
}

// The standard normal's CDF Φ and density φ, and the smoothed ramps J₁(t) = E[(t + Z)⁺] =
// tΦ + φ and J₂(t) = E[((t + Z)⁺)²]/2 = ((t² + 1)Φ + tφ)/2, Z ~ N(0, 1).
inline double normal_cdf(double t) { return 0.5 * std::erfc(-t / std::sqrt(2.0)); }
inline double normal_pdf(double t) { return std::exp(-0.5 * t * t) / std::sqrt(2.0 * M_PI); }
inline double ramp1(double t) { return t * normal_cdf(t) + normal_pdf(t); }
inline double ramp2(double t) { return 0.5 * ((t * t + 1.0) * normal_cdf(t) + t * normal_pdf(t)); }

// The same edge seen through a Gaussian blur of σ `s` along the edge's normal (object units): the
// CDF at `d` of the two uniforms plus N(0, s²). The trapezoid's CDF is (R₂(d + h₁) − R₂(d + h₀) −
// R₂(d − h₀) + R₂(d − h₁))/(AB), R₂(x) = (x⁺)²/2, and the blur turns each R₂(x) into s²·J₂(x/s);
// a width far below s is taken as zero (the error is of the order of its square).
double coverage(double d, double mu, double mv, double s) {
  if (!(s > 0.0)) return box_coverage(d, mu, mv);
  double a = std::abs(mu);
  double b = std::abs(mv);
  if (a < b) std::swap(a, b);
  // Beyond 5.5 s of the trapezoid the blur's tail is below 2·10⁻⁸.
  if (d >= 0.5 * (a + b) + 5.5 * s) return 1.0;
  if (d <= -0.5 * (a + b) - 5.5 * s) return 0.0;
  if (a < 1e-4 * s) return normal_cdf(d / s);
  if (b < 1e-4 * s) return s / a * (ramp1((d + 0.5 * a) / s) - ramp1((d - 0.5 * a) / s));
  const double h1 = 0.5 * (a + b), h0 = 0.5 * (a - b);
  const double c =
      s * s / (a * b) *
      (ramp2((d + h1) / s) - ramp2((d + h0) / s) - ramp2((d - h0) / s) + ramp2((d - h1) / s));
  return std::clamp(c, 0.0, 1.0);
}

// Coverage of a half-plane with unit normal n (object frame, pointing outward) at distance d,
// through the pixel's footprint K (pixel → object) and the map's blur: a Gaussian of σ px in the
// image has σ·|Kᵀn| along the normal on the plane.
double edge_coverage(const PlaneMap& map, const Eigen::Matrix2d& k, double nx, double ny,
                     double d) {
  const double mu = k(0, 0) * nx + k(1, 0) * ny;
  const double mv = k(0, 1) * nx + k(1, 1) * ny;
  return coverage(d, mu, mv, map.blur_px * std::hypot(mu, mv));
}

// Coverage of an axis-aligned rectangle [x0,x1]×[y0,y1] (product of the two 1-D coverages; exact
// away from its corners). `near` is the distance below which anti-aliasing is computed.
struct Rect {
  double x0, x1, y0, y1;
  // Signed inner distance (positive inside).
  double inside(double bx, double by) const {
    return std::min(std::min(bx - x0, x1 - bx), std::min(by - y0, y1 - by));
  }
  double cover(const PlaneMap& map, double u, double v, double bx, double by, double near) const {
    const double dx = std::min(bx - x0, x1 - bx);
    const double dy = std::min(by - y0, y1 - by);
    if (dx > near && dy > near) return 1.0;
    if (dx < -near || dy < -near) return 0.0;
    Eigen::Matrix2d k;
    if (!map.jacobian(u, v, k)) return dx > 0 && dy > 0 ? 1.0 : 0.0;
    const double cx = dx > near ? 1.0 : edge_coverage(map, k, 1.0, 0.0, dx);
    const double cy = dy > near ? 1.0 : edge_coverage(map, k, 0.0, 1.0, dy);
    return cx * cy;
  }
};

struct Box {
  int x0, y0, x1, y1;  // inclusive
  bool empty() const { return x1 < x0 || y1 < y0; }
};

// Outline of the object in its own frame (for the image bounding box) and its board rectangle.
Rect object_rect(const PlanarObject& obj) {
  if (const auto* t = std::get_if<DotTarget>(&obj.pattern)) {
    return {-t->margin_m, (t->cols - 1) * t->pitch_m + t->margin_m, -t->margin_m,
            (t->rows - 1) * t->pitch_m + t->margin_m};
  }
  if (const auto* c = std::get_if<Checkerboard>(&obj.pattern)) {
    const double m = c->square_m + c->margin_m;
    return {-m, c->inner_cols * c->square_m + m, -m, c->inner_rows * c->square_m + m};
  }
  const auto& p = std::get<FlatPatch>(obj.pattern);
  return {-0.5 * p.width_m, 0.5 * p.width_m, -0.5 * p.height_m, 0.5 * p.height_m};
}

// Image box of the object's rectangle (sampled outline, so distortion's curved edges are covered),
// widened by `pad` px and clipped to the image. The whole image if part of it is behind the camera.
Box image_box(const camera::Intrinsicsd& cam, const PlanarObject& obj, const Rect& r, int w, int h,
              int pad, double& max_m_per_px) {
  double umin = std::numeric_limits<double>::infinity(), vmin = umin;
  double umax = -umin, vmax = -umin;
  bool behind = false;
  const int n = 16;
  for (int s = 0; s <= n; ++s) {
    const double f = static_cast<double>(s) / n;
    const std::array<Eigen::Vector3d, 4> pts = {Eigen::Vector3d(r.x0 + f * (r.x1 - r.x0), r.y0, 0),
                                                Eigen::Vector3d(r.x0 + f * (r.x1 - r.x0), r.y1, 0),
                                                Eigen::Vector3d(r.x0, r.y0 + f * (r.y1 - r.y0), 0),
                                                Eigen::Vector3d(r.x1, r.y0 + f * (r.y1 - r.y0), 0)};
    for (const auto& p : pts) {
      const Eigen::Vector3d pc = obj.cam_from_object * p;
      if (pc.z() <= 1e-6) {
        behind = true;
        continue;
      }
      const Eigen::Vector2d uv = cam.project(pc);
      umin = std::min(umin, uv.x());
      umax = std::max(umax, uv.x());
      vmin = std::min(vmin, uv.y());
      vmax = std::max(vmax, uv.y());
    }
  }
  Box b{0, 0, w - 1, h - 1};
  if (!behind) {
    if (!(umax > -pad && vmax > -pad && umin < w + pad && vmin < h + pad)) return {0, 0, -1, -1};
    b.x0 = std::max(0, static_cast<int>(std::floor(umin)) - pad);
    b.y0 = std::max(0, static_cast<int>(std::floor(vmin)) - pad);
    b.x1 = std::min(w - 1, static_cast<int>(std::ceil(umax)) + pad);
    b.y1 = std::min(h - 1, static_cast<int>(std::ceil(vmax)) + pad);
  }
  // Largest object-metres-per-pixel over the visible part (corners and centre; the scale varies
  // monotonically across a plane, so its extremes are at the outline): the anti-aliasing reach.
  PlaneMap map(cam, obj.cam_from_object);
  max_m_per_px = 0.0;
  const std::array<Eigen::Vector2d, 5> probes = {
      Eigen::Vector2d(r.x0, r.y0), Eigen::Vector2d(r.x1, r.y0), Eigen::Vector2d(r.x0, r.y1),
      Eigen::Vector2d(r.x1, r.y1), Eigen::Vector2d(0.5 * (r.x0 + r.x1), 0.5 * (r.y0 + r.y1))};
  for (const auto& q : probes) {
    const Eigen::Vector3d pc = obj.cam_from_object * Eigen::Vector3d(q.x(), q.y(), 0);
    if (pc.z() <= 1e-6) continue;
    const Eigen::Vector2d uv = cam.project(pc);
    Eigen::Matrix2d k;
    if (map.jacobian(uv.x(), uv.y(), k)) {
      max_m_per_px = std::max(max_m_per_px, k.norm());
    }
  }
  if (behind || max_m_per_px == 0.0) max_m_per_px = std::numeric_limits<double>::infinity();
  return b;
}

// Grey float canvas over a box of the image, initialised to the background.
struct Canvas {
  Box box;
  int stride;
  std::vector<float> px;
  float& at(int u, int v) { return px[(v - box.y0) * stride + (u - box.x0)]; }
};

// Shaders: for a pixel (u, v) whose centre maps to (bx, by) on the object plane, the object's
// coverage `alpha` and grey `colour`; and a conservative distance [m] from (bx, by) to the nearest
// edge of the pattern or outline (used to fill whole tiles that no edge crosses).

// What the board shaders (dots, checkerboard) share: the board's outline on the plane and the
// image's black and white.
struct BoardShader {
  const PlaneMap& map;
  Rect board;
  double near;
  const ImageFormation& f;
  // The outline's coverage of pixel (u, v) into `alpha`; false where the pixel is off the board.
  bool cover(int u, int v, double bx, double by, double& alpha) const {
    if (board.inside(bx, by) < -near) return false;
    alpha = board.cover(map, u, v, bx, by, near);
    return !(alpha <= 0.0);
  }
  // The grey of a pixel whose pattern coverage is `dark` (0: white, 1: black).
  double grey(double dark) const { return f.white - (f.white - f.black) * dark; }
};

struct DotShader : BoardShader {
  const DotTarget& t;
  bool shade(double u, double v, double bx, double by, double& alpha, double& colour) const {
    if (!cover(u, v, bx, by, alpha)) return false;
    // The dots do not overlap and the blur is linear, so a pixel's dark fraction is the sum of
    // each dot's blurred coverage: the nearest dot's and its neighbours', whose blurred edges may
    // reach this pixel too when the gap between dots is narrow.
    const int c0 = static_cast<int>(std::lround(bx / t.pitch_m));
    const int r0 = static_cast<int>(std::lround(by / t.pitch_m));
    double dark = 0.0;
    Eigen::Matrix2d k;
    bool have_k = false, k_ok = false;
    for (int r = std::max(0, std::min(r0, t.rows - 1) - 1);
         r <= std::min(t.rows - 1, std::max(r0, 0) + 1); ++r)
      for (int c = std::max(0, std::min(c0, t.cols - 1) - 1);
           c <= std::min(t.cols - 1, std::max(c0, 0) + 1); ++c) {
        const double ex = bx - c * t.pitch_m;
        const double ey = by - r * t.pitch_m;
        const double dist = std::sqrt(ex * ex + ey * ey);
        const double d = 0.5 * t.diameter_m(r, c) - dist;  // > 0 inside the dot
        if (d > near) {
          dark += 1.0;
        } else if (d >= -near) {
          if (!have_k) {
            k_ok = map.jacobian(u, v, k);
            have_k = true;
          }
          dark += dist > 0.0 && k_ok
                      ? dot_coverage(k, ex / dist, ey / dist, d, 0.5 * t.diameter_m(r, c))
                      : (d > 0.0 ? 1.0 : 0.0);
        }
      }
    colour = grey(std::min(dark, 1.0));
    return true;
  }
  // A dot's coverage at distance d inside its rim (outward normal n, radius `radius`): the
  // straight edge's, with the rim's curvature. What spreads a point along the rim, the blur and
  // the pixel's square, of variance σ_t² = (σ² + 1/12)·|Kᵀt|² (t the tangent), meets the curved
  // rim σ_t²/(2R) further in (to first order in σ_t/R), so that the dot's level lines lie that
  // much inside the rim and its dark area stays πR² (the straight edge alone adds π·σ_t²: a ring
  // 1.5 grey too dark about a dot of 4 px radius at 0.6 px of blur).
  double dot_coverage(const Eigen::Matrix2d& k, double nx, double ny, double d,
                      double radius) const {
    const double tu = -k(0, 0) * ny + k(1, 0) * nx, tv = -k(0, 1) * ny + k(1, 1) * nx;
    const double spread = (map.blur_px * map.blur_px + 1.0 / 12.0) * (tu * tu + tv * tv);
    return edge_coverage(map, k, nx, ny, d - 0.5 * spread / radius);
  }
  double edge_distance(double bx, double by) const {
    double d = std::abs(board.inside(bx, by));
    const int c0 = static_cast<int>(std::lround(bx / t.pitch_m));
    const int r0 = static_cast<int>(std::lround(by / t.pitch_m));
    for (int r = std::max(0, r0 - 1); r <= std::min(t.rows - 1, r0 + 1); ++r)
      for (int c = std::max(0, c0 - 1); c <= std::min(t.cols - 1, c0 + 1); ++c)
        d = std::min(d, std::abs(std::sqrt((bx - c * t.pitch_m) * (bx - c * t.pitch_m) +
                                           (by - r * t.pitch_m) * (by - r * t.pitch_m)) -
                                 0.5 * t.diameter_m(r, c)));
    return d;
  }
};

bool is_black_square(const Checkerboard& cb, int ix, int iy) {
  if (ix < -1 || iy < -1 || ix > cb.inner_cols - 1 || iy > cb.inner_rows - 1) return false;
  return ((ix + iy) & 1) == 0;
}

struct CheckerShader : BoardShader {
  const Checkerboard& cb;
  bool shade(double u, double v, double bx, double by, double& alpha, double& colour) const {
    if (!cover(u, v, bx, by, alpha)) return false;
    const double s = cb.square_m;
    const int ix = static_cast<int>(std::floor(bx / s));
    const int iy = static_cast<int>(std::floor(by / s));
    const double fx = bx - ix * s;
    const double fy = by - iy * s;
    // Nearest grid line in x and y: distance (positive, the centre's side) and neighbour cell.
    const double dx = std::min(fx, s - fx);
    const double dy = std::min(fy, s - fy);
    const int nx = fx < 0.5 * s ? ix - 1 : ix + 1;
    const int ny = fy < 0.5 * s ? iy - 1 : iy + 1;
    double cx = 1.0, cy = 1.0;
    if (dx <= near || dy <= near) {
      Eigen::Matrix2d k;
      if (map.jacobian(u, v, k)) {
        if (dx <= near) cx = edge_coverage(map, k, 1.0, 0.0, dx);
        if (dy <= near) cy = edge_coverage(map, k, 0.0, 1.0, dy);
      }
    }
    const double dark = cx * cy * is_black_square(cb, ix, iy) +
                        (1.0 - cx) * cy * is_black_square(cb, nx, iy) +
                        cx * (1.0 - cy) * is_black_square(cb, ix, ny) +
                        (1.0 - cx) * (1.0 - cy) * is_black_square(cb, nx, ny);
    colour = grey(dark);
    return true;
  }
  double edge_distance(double bx, double by) const {
    const double s = cb.square_m;
    const double fx = bx - std::floor(bx / s) * s;
    const double fy = by - std::floor(by / s) * s;
    return std::min({std::abs(board.inside(bx, by)), fx, s - fx, fy, s - fy});
  }
};

struct PatchShader {
  const FlatPatch& patch;
  const PlaneMap& map;
  Rect rect;
  double near;
  bool shade(double u, double v, double bx, double by, double& alpha, double& colour) const {
    colour = patch.grey;
    if (!patch.elliptic) {
      if (rect.inside(bx, by) < -near) return false;
      alpha = rect.cover(map, u, v, bx, by, near);
      return alpha > 0.0;
    }
    // Signed distance to the ellipse, first order: (1 − g)/|∇g|, g = √((x/a)² + (y/c)²).
    const double a = 0.5 * patch.width_m, c = 0.5 * patch.height_m;
    const double g = std::sqrt((bx / a) * (bx / a) + (by / c) * (by / c));
    if (g < 1e-12) {
      alpha = 1.0;
      return true;
    }
    const double gx = bx / (a * a * g);
    const double gy = by / (c * c * g);
    const double gn = std::sqrt(gx * gx + gy * gy);
    const double d = (1.0 - g) / gn;
    if (d < -near) return false;
    alpha = d > near ? 1.0 : 0.0;
    Eigen::Matrix2d k;
    if (std::abs(d) <= near && map.jacobian(u, v, k))
      alpha = edge_coverage(map, k, gx / gn, gy / gn, d);
    return alpha > 0.0;
  }
  double edge_distance(double bx, double by) const {
    if (!patch.elliptic) return std::abs(rect.inside(bx, by));
    // The first-order ellipse distance underestimates far from the rim only by a bounded factor
    // (semi-axis ratio); divide by it to stay conservative.
    const double a = 0.5 * patch.width_m, c = 0.5 * patch.height_m;
    const double g = std::sqrt((bx / a) * (bx / a) + (by / c) * (by / c));
    return std::abs(g - 1.0) * std::min(a, c) / std::max(1.0, std::max(a, c) / std::min(a, c));
  }
};

// Paints one object. The box is walked in 32×32 tiles, split four-ways down to 4×4: a tile whose
// centre lies farther from every edge than the tile's own extent on the plane (+ the
// anti-aliasing reach) is uniform and filled from one shaded pixel; 4×4 tiles that are not are
// shaded pixel by pixel. Exact either way.
template <typename Shader>
class Painter {
 public:
  Painter(const Shader& sh, const PlaneMap& map, double near, Canvas& canvas,
          std::vector<std::pair<int, int>>* partial)
      : sh_(sh), map_(map), near_(near), canvas_(canvas), partial_(partial) {}

  void run(const Box& b) {
    const int tile = 32;
    for (int ty = b.y0; ty <= b.y1; ty += tile)
      for (int tx = b.x0; tx <= b.x1; tx += tile)
        tile_(tx, ty, std::min(b.x1, tx + tile - 1), std::min(b.y1, ty + tile - 1));
  }

 private:
  void put(int u, int v, double alpha, double colour) {
    if (partial_ && alpha < 1.0) partial_->emplace_back(u, v);
    float& p = canvas_.at(u, v);
    p = static_cast<float>(p * (1.0 - alpha) + alpha * colour);
  }
  void pixels(int x0, int y0, int x1, int y1) {
    for (int v = y0; v <= y1; ++v)
      for (int u = x0; u <= x1; ++u) {
        double bx, by, alpha = 0, colour = 0;
        if (!map_(u, v, bx, by)) continue;
        if (sh_.shade(u, v, bx, by, alpha, colour)) put(u, v, alpha, colour);
      }
  }
  void tile_(int x0, int y0, int x1, int y1) {
    const int uc = (x0 + x1) / 2, vc = (y0 + y1) / 2;
    double cx = 0, cy = 0;
    bool uniform = map_(uc, vc, cx, cy);
    if (uniform) {
      double reach = 0;
      const int us[2] = {x0, x1}, vs[2] = {y0, y1};
      for (int i = 0; i < 2 && uniform; ++i)
        for (int j = 0; j < 2 && uniform; ++j) {
          double qx = 0, qy = 0;
          uniform = map_(us[i], vs[j], qx, qy);
          reach = std::max(reach, (qx - cx) * (qx - cx) + (qy - cy) * (qy - cy));
        }
      // 1.05: the map's departure from affine across a tile is far below 5 %.
      uniform = uniform && sh_.edge_distance(cx, cy) > 1.05 * std::sqrt(reach) + near_;
    }
    if (uniform) {
      double alpha = 0, colour = 0;
      if (!sh_.shade(uc, vc, cx, cy, alpha, colour)) return;  // wholly outside the object
      for (int v = y0; v <= y1; ++v)
        for (int u = x0; u <= x1; ++u) put(u, v, alpha, colour);
      return;
    }
    if (x1 - x0 < 4 && y1 - y0 < 4) {
      pixels(x0, y0, x1, y1);
      return;
    }
    const int xm = (x0 + x1) / 2, ym = (y0 + y1) / 2;
    tile_(x0, y0, xm, ym);
    if (xm + 1 <= x1) tile_(xm + 1, y0, x1, ym);
    if (ym + 1 <= y1) tile_(x0, ym + 1, xm, y1);
    if (xm + 1 <= x1 && ym + 1 <= y1) tile_(xm + 1, ym + 1, x1, y1);
  }

  const Shader& sh_;
  const PlaneMap& map_;
  double near_;
  Canvas& canvas_;
  std::vector<std::pair<int, int>>* partial_;  ///< where the object's coverage was partial
};

template <typename Shader>
void paint(const Shader& sh, const PlaneMap& map, const Box& b, double near, Canvas& canvas,
           std::vector<std::pair<int, int>>* partial = nullptr) {
  Painter<Shader>(sh, map, near, canvas, partial).run(b);
}

// An object without blur, for the overlaps of one object's edge with another's (render): its
// coverage and grey at any image position, the pixel's footprint kept.
struct SharpObject {
  std::unique_ptr<PlaneMap> map;  // on the heap: the shader refers to it
  Box box;
  std::function<bool(double, double, double, double, double&, double&)> shader;
  bool shade(double u, double v, double& alpha, double& colour) const {
    double bx, by;
    if (!(*map)(u, v, bx, by)) return false;
    return shader(u, v, bx, by, alpha, colour);
  }
};

template <typename Shader>
std::function<bool(double, double, double, double, double&, double&)> shader_function(Shader sh) {
  return [sh](double u, double v, double bx, double by, double& alpha, double& colour) {
    return sh.shade(u, v, bx, by, alpha, colour);
  };
}

// Probabilists' Gauss–Hermite rule of 7 nodes: Σ wᵢ f(xᵢ) ≈ E[f(Z)], Z ~ N(0, 1).
constexpr double kHermiteX[7] = {-3.750439717725742, -2.366759410734541, -1.154405394739968, 0.0,
                                 1.154405394739968,  2.366759410734541,  3.750439717725742};
constexpr double kHermiteW[7] = {0.000548268855972, 0.030757123967586, 0.240123178605013,
                                 0.457142857142857, 0.240123178605013, 0.030757123967586,
                                 0.000548268855972};

// `obj` without blur (rect, box and reach as render computed them for it).
SharpObject sharp_object(const camera::Intrinsicsd& cam, const PlanarObject& obj, const Rect& rect,
                         const Box& box, double reach, const ImageFormation& formation) {
  SharpObject so{std::make_unique<PlaneMap>(cam, obj.cam_from_object, 0.0), box, {}};
  const PlaneMap& map = *so.map;
  const double near = std::isfinite(reach) ? 1.5 * reach : 1e9;
  if (const auto* t = std::get_if<DotTarget>(&obj.pattern)) {
    so.shader = shader_function(DotShader{{map, rect, near, formation}, *t});
  } else if (const auto* c = std::get_if<Checkerboard>(&obj.pattern)) {
    so.shader = shader_function(CheckerShader{{map, rect, near, formation}, *c});
  } else {
    so.shader = shader_function(PatchShader{std::get<FlatPatch>(obj.pattern), map, rect, near});
  }
  return so;
}

// The blurred coverage of the last of `sharp`, composited over what lies below as
// p·(1 − α) + α·c, is exact only where that is uniform across the blur. Where its blurred edge
// meets an earlier object's (a card grazing a dot: the `partial` pixels inside an earlier
// object's box) the blur must act on the sharp composite, as a lens does: there the pixel is the
// composite of all of `sharp` without blur (each object's pixel footprint kept), averaged over
// the blur's Gaussian of σ `sigma_px` by a 7×7 Gauss–Hermite rule.
void blur_where_edges_meet(const std::vector<std::pair<int, int>>& partial,
                           const std::vector<SharpObject>& sharp, double sigma_px, float background,
                           Canvas& canvas) {
  for (const auto& [u, v] : partial) {
    bool below = false;
    for (size_t j = 0; j + 1 < sharp.size() && !below; ++j) {
      const Box& b = sharp[j].box;
      below = u >= b.x0 && u <= b.x1 && v >= b.y0 && v <= b.y1;
    }
    if (!below) continue;
    double value = 0.0;
    for (int a = 0; a < 7; ++a)
      for (int b = 0; b < 7; ++b) {
        const double uu = u + sigma_px * kHermiteX[a], vv = v + sigma_px * kHermiteX[b];
        double p = background;
        for (const SharpObject& o : sharp) {
          double alpha = 0, colour = 0;
          if (o.shade(uu, vv, alpha, colour)) p = p * (1.0 - alpha) + alpha * colour;
        }
        value += kHermiteW[a] * kHermiteW[b] * p;
      }
    canvas.at(u, v) = static_cast<float>(value);
  }
}

}  // namespace

void ImageFormation::check() const {
  auto grey_ok = [](int g) { return g >= 0 && g <= 255; };
  if (!(blur_sigma_px >= 0.0 && blur_sigma_px < 50.0))
    throw InvalidArgument("ImageFormation.blur_sigma_px must be in [0, 50), got " +
                          std::to_string(blur_sigma_px));
  if (!(noise_sigma_grey >= 0.0 && noise_sigma_grey < 100.0))
    throw InvalidArgument("ImageFormation.noise_sigma_grey must be in [0, 100), got " +
                          std::to_string(noise_sigma_grey));
  if (!(gradient >= 0.0 && gradient < 1.0))
    throw InvalidArgument("ImageFormation.gradient must be in [0, 1), got " +
                          std::to_string(gradient));
  if (!grey_ok(black)) throw InvalidArgument("ImageFormation.black must be 0..255");
  if (!grey_ok(white)) throw InvalidArgument("ImageFormation.white must be 0..255");
  if (!grey_ok(background)) throw InvalidArgument("ImageFormation.background must be 0..255");
}

vpImage<unsigned char> render(const camera::Intrinsicsd& cam, unsigned width, unsigned height,
                              const std::vector<PlanarObject>& objects,
                              const ImageFormation& formation, uint64_t seed) {
  formation.check();
  if (width == 0 || height == 0 || width > 65536 || height > 65536)
    throw InvalidArgument("render: image size must be 1..65536 each, got " + std::to_string(width) +
                          "x" + std::to_string(height));
  if (!(cam.px > 0.0 && cam.py > 0.0))
    throw InvalidArgument("render: camera focal lengths px, py must be positive");
  cam.check();
  const int w = static_cast<int>(width);
  const int h = static_cast<int>(height);
  // The blur's reach: 5σ (its tail beyond is below 3·10⁻⁷ of the contrast).
  const int pad = 2 + static_cast<int>(std::ceil(5.0 * formation.blur_sigma_px));

  // Boxes of all objects and their union (the only region that is rendered and blurred).
  std::vector<Box> boxes(objects.size());
  std::vector<double> reach(objects.size());
  Box all{w, h, -1, -1};
  for (size_t i = 0; i < objects.size(); ++i) {
    const Rect r = object_rect(objects[i]);
    boxes[i] = image_box(cam, objects[i], r, w, h, pad, reach[i]);
    if (boxes[i].empty()) continue;
    all.x0 = std::min(all.x0, boxes[i].x0);
    all.y0 = std::min(all.y0, boxes[i].y0);
    all.x1 = std::max(all.x1, boxes[i].x1);
    all.y1 = std::max(all.y1, boxes[i].y1);
  }
  const float bg = static_cast<float>(formation.background);
  Canvas canvas{all, 0, {}};
  // With blur, the objects painted so far without it, for where their edges meet.
  const bool blurred = formation.blur_sigma_px > 0.0;
  std::vector<SharpObject> sharp;
  if (!all.empty()) {
    canvas.stride = all.x1 - all.x0 + 1;
    canvas.px.assign(static_cast<size_t>(canvas.stride) * (all.y1 - all.y0 + 1), bg);
    for (size_t i = 0; i < objects.size(); ++i) {
      if (boxes[i].empty()) continue;
      const PlanarObject& obj = objects[i];
      const PlaneMap map(cam, obj.cam_from_object, formation.blur_sigma_px);
      if (!map.valid) continue;  // plane seen edge-on: nothing visible
      const Rect rect = object_rect(obj);
      // Anti-aliasing reach: a pixel footprint's half-diagonal in object metres, with margin, and
      // the blur's 5σ (reach[i] is |K|_F, at least √2 times the metres per pixel along any edge).
      const double near =
          std::isfinite(reach[i]) ? (1.5 + 3.6 * formation.blur_sigma_px) * reach[i] : 1e9;
      // Where this object's blurred edge is partial over an object painted before, record it.
      std::vector<std::pair<int, int>> partial;
      std::vector<std::pair<int, int>>* over = blurred && !sharp.empty() ? &partial : nullptr;
      if (const auto* t = std::get_if<DotTarget>(&obj.pattern)) {
        paint(DotShader{{map, rect, near, formation}, *t}, map, boxes[i], near, canvas, over);
      } else if (const auto* c = std::get_if<Checkerboard>(&obj.pattern)) {
        paint(CheckerShader{{map, rect, near, formation}, *c}, map, boxes[i], near, canvas, over);
      } else {
        paint(PatchShader{std::get<FlatPatch>(obj.pattern), map, rect, near}, map, boxes[i], near,
              canvas, over);
      }
      if (blurred) {
        sharp.push_back(sharp_object(cam, obj, rect, boxes[i], reach[i], formation));
        blur_where_edges_meet(partial, sharp, formation.blur_sigma_px, bg, canvas);
      }
    }
  }

  // Illumination gradient and noise over the whole image, then rounding to 8 bits.
  vpImage<unsigned char> image(height, width);
  NoiseStream noise(seed);
  const double sigma = formation.noise_sigma_grey;
  const double du = w > 1 ? 0.5 * formation.gradient / (w - 1) : 0.0;
  const double dv = h > 1 ? 0.5 * formation.gradient / (h - 1) : 0.0;
  const double g0 = 1.0 - 0.5 * formation.gradient;
  std::vector<float> line(w);
  for (int v = 0; v < h; ++v) {
    const bool in_rows = !all.empty() && v >= all.y0 && v <= all.y1;
    std::fill(line.begin(), line.end(), bg);
    if (in_rows) {
      std::copy(canvas.px.begin() + (v - all.y0) * canvas.stride,
                canvas.px.begin() + (v - all.y0 + 1) * canvas.stride, line.begin() + all.x0);
    }
    noise.fill(line.data(), w, static_cast<float>(sigma), static_cast<float>(g0 + dv * v),
               static_cast<float>(du), image[v]);
  }
  return image;
}

vpImagePoint project_point(const camera::Intrinsicsd& cam, const Eigen::Vector3d& p_in_cam) {
  if (!(p_in_cam.z() > 0.0))
    throw InvalidArgument("project_point: point is not in front of the camera (z <= 0)");
  const Eigen::Vector2d uv = cam.project(p_in_cam);
  return vpImagePoint(uv.y(), uv.x());
}

std::vector<vpImagePoint> true_dot_centres(const camera::Intrinsicsd& cam,
                                           const Rigid3d& cam_from_target,
                                           const DotTarget& target) {
  std::vector<vpImagePoint> out;
  out.reserve(target.num_dots());
  for (const auto& q : target.dots_in_target())
    out.push_back(project_point(cam, cam_from_target * q));
  return out;
}

}  // namespace omni::sim
