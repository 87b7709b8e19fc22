// Analytic anti-aliased rendering of planar objects (see render.hpp, docs/vision.md "Renderer").
#include "core/sim/render.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>

#include "core/common/error.hpp"
#include "core/sim/render_noise.hpp"

namespace omni::sim {
namespace {

// Pixel → object plane. b = (H⁻¹·(x, y, 1)) dehomogenised, H = [r1 r2 t] of cam_from_object.
struct PlaneMap {
  const camera::Intrinsicsd* cam;
  Eigen::Matrix3d h_inv;
  bool valid = false;
  PlaneMap(const camera::Intrinsicsd& c, const Rigid3d& cam_from_object) : cam(&c) {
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
  // K = ∂b/∂(u, v), central differences over the pixel (the mean Jacobian across its footprint).
  bool jacobian(double u, double v, Eigen::Matrix2d& k) const {
    double ax, ay, bx, by, cx, cy, dx, dy;
    if (!(*this)(u + 0.5, v, ax, ay) || !(*this)(u - 0.5, v, bx, by) ||
        !(*this)(u, v + 0.5, cx, cy) || !(*this)(u, v - 0.5, dx, dy))
      return false;
    k << ax - bx, cx - dx, ay - by, cy - dy;
    return true;
  }
};

// Area of the unit pixel square on the inner side of a straight edge: the CDF at `d` of the sum of
// two uniforms of widths A = |m_u|, B = |m_v| (a trapezoid). m = Kᵀ·n_b, d = signed distance to the
// edge in object units (positive inside). Exact for a straight edge and an affine pixel footprint.
double coverage(double d, double mu, double mv) {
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

// Coverage of a half-plane with unit normal n (object frame, pointing outward) at distance d.
double edge_coverage(const Eigen::Matrix2d& k, double nx, double ny, double d) {
  const double mu = k(0, 0) * nx + k(1, 0) * ny;
  const double mv = k(0, 1) * nx + k(1, 1) * ny;
  return coverage(d, mu, mv);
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
    const double cx = dx > near ? 1.0 : edge_coverage(k, 1.0, 0.0, dx);
    const double cy = dy > near ? 1.0 : edge_coverage(k, 0.0, 1.0, dy);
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
  bool shade(int u, int v, double bx, double by, double& alpha, double& colour) const {
    if (!cover(u, v, bx, by, alpha)) return false;
    const int c = std::clamp(static_cast<int>(std::lround(bx / t.pitch_m)), 0, t.cols - 1);
    const int r = std::clamp(static_cast<int>(std::lround(by / t.pitch_m)), 0, t.rows - 1);
    const double ex = bx - c * t.pitch_m;
    const double ey = by - r * t.pitch_m;
    const double dist = std::sqrt(ex * ex + ey * ey);
    const double d = 0.5 * t.diameter_m(r, c) - dist;  // > 0 inside the dot
    double dark = d > near ? 1.0 : 0.0;
    if (std::abs(d) <= near) {
      Eigen::Matrix2d k;
      if (dist > 0.0 && map.jacobian(u, v, k)) {
        dark = edge_coverage(k, ex / dist, ey / dist, d);
      } else {
        dark = d > 0.0 ? 1.0 : 0.0;
      }
    }
    colour = grey(dark);
    return true;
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
  bool shade(int u, int v, double bx, double by, double& alpha, double& colour) const {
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
        if (dx <= near) cx = edge_coverage(k, 1.0, 0.0, dx);
        if (dy <= near) cy = edge_coverage(k, 0.0, 1.0, dy);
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
  bool shade(int u, int v, double bx, double by, double& alpha, double& colour) const {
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
    if (std::abs(d) <= near && map.jacobian(u, v, k)) alpha = edge_coverage(k, gx / gn, gy / gn, d);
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
  Painter(const Shader& sh, const PlaneMap& map, double near, Canvas& canvas)
      : sh_(sh), map_(map), near_(near), canvas_(canvas) {}

  void run(const Box& b) {
    const int tile = 32;
    for (int ty = b.y0; ty <= b.y1; ty += tile)
      for (int tx = b.x0; tx <= b.x1; tx += tile)
        tile_(tx, ty, std::min(b.x1, tx + tile - 1), std::min(b.y1, ty + tile - 1));
  }

 private:
  void put(int u, int v, double alpha, double colour) {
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
};

template <typename Shader>
void paint(const Shader& sh, const PlaneMap& map, const Box& b, double near, Canvas& canvas) {
  Painter<Shader>(sh, map, near, canvas).run(b);
}

// Separable Gaussian blur of the canvas (its outside is the flat background, replicated).
void blur(Canvas& canvas, double sigma, float background) {
  if (sigma <= 0.0) return;
  const int rad = std::max(1, static_cast<int>(std::ceil(3.0 * sigma)));
  std::vector<float> kernel(2 * rad + 1);
  double sum = 0.0;
  for (int i = -rad; i <= rad; ++i) {
    kernel[i + rad] = static_cast<float>(std::exp(-0.5 * i * i / (sigma * sigma)));
    sum += kernel[i + rad];
  }
  for (auto& k : kernel) k = static_cast<float>(k / sum);
  const int w = canvas.stride;
  const int h = static_cast<int>(canvas.px.size()) / w;
  std::vector<float> row(w + 2 * rad), tmp(canvas.px.size());
  for (int y = 0; y < h; ++y) {
    std::fill(row.begin(), row.end(), background);
    std::copy(canvas.px.begin() + y * w, canvas.px.begin() + (y + 1) * w, row.begin() + rad);
    for (int x = 0; x < w; ++x) {
      float acc = 0.f;
      for (int i = 0; i <= 2 * rad; ++i) acc += kernel[i] * row[x + i];
      tmp[y * w + x] = acc;
    }
  }
  std::vector<float> acc(w);
  for (int y = 0; y < h; ++y) {
    std::fill(acc.begin(), acc.end(), 0.f);
    for (int i = -rad; i <= rad; ++i) {
      const int yy = y + i;
      const float k = kernel[i + rad];
      if (yy < 0 || yy >= h) {
        for (int x = 0; x < w; ++x) acc[x] += k * background;
      } else {
        const float* src = &tmp[yy * w];
        for (int x = 0; x < w; ++x) acc[x] += k * src[x];
      }
    }
    std::copy(acc.begin(), acc.end(), canvas.px.begin() + y * w);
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
  const int pad = 2 + static_cast<int>(std::ceil(3.0 * formation.blur_sigma_px));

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
  if (!all.empty()) {
    canvas.stride = all.x1 - all.x0 + 1;
    canvas.px.assign(static_cast<size_t>(canvas.stride) * (all.y1 - all.y0 + 1), bg);
    for (size_t i = 0; i < objects.size(); ++i) {
      if (boxes[i].empty()) continue;
      const PlanarObject& obj = objects[i];
      const PlaneMap map(cam, obj.cam_from_object);
      if (!map.valid) continue;  // plane seen edge-on: nothing visible
      const Rect rect = object_rect(obj);
      // Anti-aliasing reach: a pixel footprint's half-diagonal in object metres, with margin.
      const double near = std::isfinite(reach[i]) ? 1.5 * reach[i] : 1e9;
      if (const auto* t = std::get_if<DotTarget>(&obj.pattern)) {
        paint(DotShader{{map, rect, near, formation}, *t}, map, boxes[i], near, canvas);
      } else if (const auto* c = std::get_if<Checkerboard>(&obj.pattern)) {
        paint(CheckerShader{{map, rect, near, formation}, *c}, map, boxes[i], near, canvas);
      } else {
        paint(PatchShader{std::get<FlatPatch>(obj.pattern), map, rect, near}, map, boxes[i], near,
              canvas);
      }
    }
    blur(canvas, formation.blur_sigma_px, bg);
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
