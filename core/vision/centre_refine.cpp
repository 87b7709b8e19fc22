// Sub-pixel dot centre refinement (see centre_refine.hpp).
#include "core/vision/centre_refine.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <vector>

#include "core/common/error.hpp"

namespace omni::vision {
namespace {

// The dot's moment ellipse as a quadratic form: q(d) = (A·dx² + 2B·dx·dy + C·dy²)/4 = 1 on the
// boundary of a filled ellipse with these second moments.
struct Ellipse {
  double A, B, C, rho_min, rho_max;
  explicit Ellipse(const Eigen::Matrix2d& cov) {
    const Eigen::Matrix2d info = cov.inverse();
    A = info(0, 0);
    B = info(0, 1);
    C = info(1, 1);
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov);
    rho_min = 2.0 * std::sqrt(std::max(0.0, es.eigenvalues()(0)));
    rho_max = 2.0 * std::sqrt(std::max(0.0, es.eigenvalues()(1)));
  }
  double q(double dx, double dy) const {
    return 0.25 * (A * dx * dx + 2 * B * dx * dy + C * dy * dy);
  }
  // Column span [x0, x1] (relative) of the scaled ellipse q ≤ s² at row offset dy; false if empty.
  bool span(double dy, double s, double& x0, double& x1) const {
    const double disc = B * B * dy * dy - A * (C * dy * dy - 4.0 * s * s);
    if (disc < 0) return false;
    const double r = std::sqrt(disc);
    x0 = (-B * dy - r) / A;
    x1 = (-B * dy + r) / A;
    return true;
  }
  // The pixel rows [v0, v1] the scaled ellipse about row cy may reach (one row of slack), within
  // [0, hi].
  void rows(double cy, double s, int hi, int& v0, int& v1) const {
    const double reach = s * std::sqrt(4.0 * A / (A * C - B * B)) + 1;
    v0 = std::max(0, static_cast<int>(std::ceil(cy - reach)));
    v1 = std::min(hi, static_cast<int>(std::floor(cy + reach)));
  }
  // The pixel columns [u0, u1] of the scaled ellipse about column cx at row offset dy, within
  // [lo, hi]; false if the row misses it.
  bool columns(double cx, double dy, double s, int lo, int hi, int& u0, int& u1) const {
    double x0, x1;
    if (!span(dy, s, x0, x1)) return false;
    u0 = std::max(lo, static_cast<int>(std::ceil(cx + x0)));
    u1 = std::min(hi, static_cast<int>(std::floor(cx + x1)));
    return true;
  }
};

// True when the cut below would keep every ring pixel (no neighbour, board edge or stray mark in
// the ring: the common case), decided without the two selections over the whole ring. The median
// is the same order statistic, found through a histogram of fixed 1/4-grey bins about 0 (the
// residuals of a plane fitted to all of the ring have mean 0) and a selection within its bin
// only; the median absolute deviation is only bounded from below by a count. False means
// "not shown clean": the caller then takes the full path, so the result is the same either way.
bool ring_is_clean(const std::vector<float>& resid, double min_resid) {
  constexpr int kBins = 256;
  constexpr double kPerGrey = 4.0, kOrigin = 32.0;  // bins cover [-32, 32) grey, ends open
  auto bin_of = [](float r) {
    const double t = (r + kOrigin) * kPerGrey;  // monotone in r: the bins keep the order
    return !(t > 0) ? 0 : t >= kBins - 1 ? kBins - 1 : static_cast<int>(t);
  };
  int count[kBins] = {};
  for (const float r : resid) ++count[bin_of(r)];
  const size_t mid = resid.size() / 2;
  size_t below = 0;
  int b = 0;
  while (below + count[b] <= mid) below += count[b++];
  thread_local std::vector<float> in_bin;
  in_bin.clear();
  for (const float r : resid)
    if (bin_of(r) == b) in_bin.push_back(r);
  std::nth_element(in_bin.begin(), in_bin.begin() + (mid - below), in_bin.end());
  const double med = in_bin[mid - below];
  // The cut is med − max(6, 4·1.4826·MAD): at least 6 grey below the median.
  if (min_resid >= med - 6.0) return true;
  // Otherwise the lowest pixel is kept if the MAD reaches `need` (with a relative slack far above
  // the rounding): so it does if at most `mid` deviations are smaller than `need`.
  const double need = (med - min_resid) / (4.0 * 1.4826) * (1.0 + 1e-7);
  size_t nearer = 0;
  for (const float r : resid) nearer += static_cast<float>(std::abs(r - med)) < need;
  return nearer <= mid;
}

// The first-order distance of offset d from the ellipse q = 1, (f − 1)/|∇f| with f = √q,
// ∇q = M·d/2: exact for a circle, and even in d (a band of it is point-symmetric about c).
inline double edge_distance(const Ellipse& e, double dx, double dy, double* f_out) {
  const double q = e.q(dx, dy);
  const double gx = e.A * dx + e.B * dy, gy = e.B * dx + e.C * dy;
  const double g = std::sqrt(gx * gx + gy * gy);
  const double f = std::sqrt(q);
  *f_out = f;
  return g > 0 ? 4.0 * f * (f - 1.0) / g : -1e30;
}

// The pixels within `b` of the ellipse `e` about c (the band of pass 3 and of the edge's
// measurement), row by row: visit(dx, dy, d, f, w) for each band pixel at offset (dx, dy), with its
// distance d to the ellipse, f = √q and its weight w = (bg − I)/(bg·(1 − dark/bg₀)) (the background
// from the plane about c0), and inner(dy, i0, i1) once per row for the run deeper than b inside
// (i0 > i1: none), whose pixels are not visited.
template <class Visit, class Inner>
void for_band(const vpImage<unsigned char>& image, const Ellipse& e, const Eigen::Vector2d& c,
              double b, const Eigen::Vector3d& plane, const Eigen::Vector2d& c0, double dark,
              Visit visit, Inner inner) {
  const double scale = 1.0 / (1.0 - dark / plane(0));
  const double s_out = 1.0 + b / e.rho_min;  // encloses every pixel less than b outside
  const double s_in = 1.0 - b / e.rho_min;   // inside it every pixel is more than b inside
  const int W = static_cast<int>(image.getWidth());
  const int H = static_cast<int>(image.getHeight());
  int v0, v1;
  e.rows(c.y(), s_out, H - 1, v0, v1);
  for (int v = v0; v <= v1; ++v) {
    const double dy = v - c.y();
    int u0, u1;
    if (!e.columns(c.x(), dy, s_out, 0, W - 1, u0, u1)) continue;
    int i0 = u1 + 1, i1 = u1;
    if (!(s_in > 0 && e.columns(c.x(), dy, s_in, u0, u1, i0, i1) && i1 >= i0)) {
      i0 = u1 + 1;
      i1 = u1;
    }
    inner(dy, i0, i1);
    const unsigned char* row = image[static_cast<unsigned>(v)];
    const double bg_row = plane(0) + plane(2) * (v - c0.y());
    auto at = [&](int u) {
      const double dx = u - c.x();
      double f;
      const double d = edge_distance(e, dx, dy, &f);
      const double bg = bg_row + plane(1) * (u - c0.x());
      visit(dx, dy, d, f, (bg - row[u]) / bg * scale);
    };
    for (int u = u0; u < std::min(i0, u1 + 1); ++u) at(u);
    for (int u = std::max(i1 + 1, i0); u <= u1; ++u) at(u);
  }
}

// The normal distribution's upper tail Q and density φ.
inline double upper_tail(double t) { return 0.5 * std::erfc(t / std::sqrt(2.0)); }
inline double density(double t) { return std::exp(-0.5 * t * t) / std::sqrt(2.0 * M_PI); }

// Pass 3: the centroid of the dot's edge band only. Each pixel's weight is known in expectation
// away from the edge (1 deeper than `b` inside the dot's ellipse, 0 as far outside), so those
// pixels enter with that value instead of their noisy one, and only the band is measured. A
// point-symmetric dot (an ellipse, blurred by a symmetric kernel) centred on the band is a fixed
// point whatever the band's width, so the centre is still the area centroid; the band must only
// hold the blurred edge (b ≥ 2σ of the edge: kEdgeBandSigmas). The ellipse is the moments' less
// `spread_px2`: the blur's and the pixel's σ², by which they widen the dot, so that the band is
// centred on the edge (with the pixel's 1/12 px² alone it lies 2σ²/ρ outwards, 0.07 px for a 10 px
// radius at 0.6 px blur, 0.45 px at 1.5 px). The band's weight is w = (bg − I)/(bg·(1 − dark/bg₀)):
// the illumination is a gain, so the dark level scales with the background (with bg − dark
// instead the weight inside the band grows along the gradient and pulls the centre up it).
// Returns NaN when the band is degenerate.
Eigen::Vector2d band_centre(const vpImage<unsigned char>& image, Eigen::Vector2d c,
                            const Eigen::Matrix2d& moments_px2, double spread_px2,
                            const Eigen::Vector3d& plane, const Eigen::Vector2d& c0, double dark,
                            double b) {
  const Eigen::Vector2d nan(std::nan(""), std::nan(""));
  const Eigen::Matrix2d shape = moments_px2 - Eigen::Matrix2d::Identity() * spread_px2;
  if (!(shape.determinant() > 1e-6) || !(shape.trace() > 0)) return nan;
  const Ellipse e(shape);
  if (!(e.rho_min > 0.3)) return nan;
  // One round: a band off the centre by δ still gives the centroid up to the blur's tail beyond
  // b times δ (the pixels it moves over weigh their expectation either way), so no recentring.
  double sw = 0, su = 0, sv = 0;
  for_band(
      image, e, c, b, plane, c0, dark,
      [&](double dx, double dy, double dist, double, double w_pixel) {
        if (dist >= b) return;
        const double w = dist > -b ? w_pixel : 1.0;
        sw += w;
        su += w * dx;
        sv += w * dy;
      },
      // Deep inside (within the ellipse scaled by s_in, at least b from its edge) every pixel
      // weighs 1: that run's sums in closed form, no pixel read.
      [&](double dy, int i0, int i1) {
        if (i1 < i0) return;
        const double n = i1 - i0 + 1;
        sw += n;
        su += n * (0.5 * (i0 + i1) - c.x());
        sv += n * dy;
      });
  if (!(sw > 1.0)) return nan;
  return c + Eigen::Vector2d(su / sw, sv / sw);
}

// Pass 4: the centre that best explains the edge band's pixels, by least squares (the maximum
// likelihood under the pixels' noise): the band's weights w against the blurred ellipse's
// expected weight Q((d − o)/σ) (d the distance to the ellipse about the centre c, σ the edge's,
// o the edge's offset, fitted with c so that an ellipse of the wrong size is no error), by
// Gauss–Newton from `c`. ∂/∂c = φ/σ·n (n the edge's normal), ∂/∂o = φ/σ: each pixel counts by
// the slope of the edge it lies on, so that the pixels where the edge is flat, which carry
// noise but no position, count for little. The band's centroid weighs them all alike, and its
// centres' noise is 1.2–1.3× the Cramér–Rao bound's σ, this fit's 1.02–1.05× (docs/vision.md
// "Detection" step 3). The model is point-symmetric about c, as the dot's image is, so an error
// of its size, σ or profile moves no centre. NaN if the fit is degenerate, leaves the band or
// does not converge in five steps.
Eigen::Vector2d edge_fit_centre(const vpImage<unsigned char>& image, Eigen::Vector2d c,
                                const Eigen::Matrix2d& moments_px2, double sigma_px,
                                const Eigen::Vector3d& plane, const Eigen::Vector2d& c0,
                                double dark, double b) {
  const Eigen::Vector2d nan(std::nan(""), std::nan(""));
  const Eigen::Matrix2d shape = moments_px2 - Eigen::Matrix2d::Identity() * sigma_px * sigma_px;
  if (!(shape.determinant() > 1e-6) || !(shape.trace() > 0) || !(sigma_px > 0)) return nan;
  const Ellipse e(shape);
  if (!(e.rho_min > 0.3)) return nan;
  const Eigen::Vector2d start = c;
  double offset = 0;
  for (int it = 0; it < 5; ++it) {
    Eigen::Matrix3d n = Eigen::Matrix3d::Zero();
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    for_band(
        image, e, c, b, plane, c0, dark,
        [&](double dx, double dy, double dist, double, double w) {
          if (!(std::abs(dist) < b)) return;
          const double gx = e.A * dx + e.B * dy, gy = e.B * dx + e.C * dy;
          const double gn = std::hypot(gx, gy);
          if (!(gn > 0)) return;
          const double t = (dist - offset) / sigma_px;
          const double slope = density(t) / sigma_px;
          const Eigen::Vector3d a(slope * gx / gn, slope * gy / gn, slope);
          n += a * a.transpose();
          g += a * (w - upper_tail(t));
        },
        [](double, int, int) {});
    if (!(n.determinant() > 0)) return nan;
    const Eigen::Vector3d step = n.ldlt().solve(g);
    if (!step.allFinite()) return nan;
    c += step.head<2>();
    offset += step(2);
    if ((c - start).norm() > b || std::abs(offset) > b) return nan;
    // Converged: the centre. Five steps without converging: not a minimum, the caller keeps the
    // band's centroid.
    if (step.head<2>().norm() < 1e-4) return c;
  }
  return nan;
}

// The two moments of an erf edge w(d) = Q((d − e)/σ) about a step at d = 0, over |d| < D:
// T0 = ∫ (w − [d < 0]) dd, T1 = ∫ 2d·(w − [d < 0]) dd. Over the whole line T0 = e and
// T1 = σ² + e²; the band cuts the tails, so both are taken in closed form over it
// (∫Q = tQ − φ, ∫tQ = t²Q/2 + (Φ − tφ)/2).
void edge_moments(double e, double sigma, double D, double* t0, double* t1) {
  const double a = (-D - e) / sigma, z = (D - e) / sigma;
  auto i0 = [](double t) { return t * upper_tail(t) - density(t); };
  auto i1 = [](double t) {
    return 0.5 * t * t * upper_tail(t) + 0.5 * ((1.0 - upper_tail(t)) - t * density(t));
  };
  const double q0 = i0(z) - i0(a), q1 = i1(z) - i1(a);
  *t0 = sigma * q0 - D;
  *t1 = 2.0 * e * sigma * q0 + 2.0 * sigma * sigma * q1 + D * D;
}

// σ of the blurred edge from the normalised profile within D of the ellipse of the moments less
// the pixel's footprint: per pixel the weight w of the band (above) against its distance d, each
// weighted by 1/f (f = √q: the scaled ellipse's area grows with f, so that the sums are per unit
// length of the edge whatever its curvature). m0 = ∫(w − [d < 0]) and m1 = ∫2d·(w − [d < 0]) per
// unit length are the edge's offset e and σ² + e² (the moments' ellipse lies outside the edge,
// widened by the blur); solved for (e, σ) with the band's cut (edge_moments) by Newton. One pass
// over the band's pixels, no fit per pixel. NaN when the edge is not measurable (σ ≫ D).
double edge_sigma(const vpImage<unsigned char>& image, const Eigen::Vector2d& c,
                  const Eigen::Matrix2d& moments_px2, const Eigen::Vector3d& plane,
                  const Eigen::Vector2d& c0, double dark, double D) {
  const double nan = std::nan("");
  const Eigen::Matrix2d shape = moments_px2 - Eigen::Matrix2d::Identity() / 12.0;
  if (!(shape.determinant() > 1e-6) || !(shape.trace() > 0) || !(D > 0)) return nan;
  const Ellipse e(shape);
  if (!(e.rho_min > D)) return nan;
  double sn = 0, s0 = 0, s1 = 0;
  for_band(
      image, e, c, D, plane, c0, dark,
      [&](double, double, double d, double f, double w) {
        if (!(std::abs(d) < D) || !(f > 0)) return;
        const double g = w - (d < 0 ? 1.0 : 0.0);
        const double k = 1.0 / f;
        sn += k;
        s0 += k * g;
        s1 += k * 2.0 * d * g;
      },
      [](double, int, int) {});
  if (!(sn > 8.0)) return nan;
  const double per_length = 2.0 * D / sn;  // the band is 2D wide: its length is sn / (2D)
  const double m0 = s0 * per_length, m1 = s1 * per_length;
  double off = m0, sigma = std::sqrt(std::max(m1 - m0 * m0, 0.01));
  for (int it = 0; it < 12; ++it) {
    double t0, t1, a0, a1, b0, b1;
    const double h = 1e-5;
    edge_moments(off, sigma, D, &t0, &t1);
    edge_moments(off + h, sigma, D, &a0, &a1);
    edge_moments(off, sigma + h, D, &b0, &b1);
    const double j00 = (a0 - t0) / h, j10 = (a1 - t1) / h, j01 = (b0 - t0) / h, j11 = (b1 - t1) / h;
    const double det = j00 * j11 - j01 * j10;
    if (!(std::abs(det) > 1e-12)) return nan;
    const double r0 = m0 - t0, r1 = m1 - t1;
    const double de = (j11 * r0 - j01 * r1) / det, ds = (j00 * r1 - j10 * r0) / det;
    off += std::max(-0.5, std::min(0.5, de));
    sigma = std::max(0.05, sigma + std::max(-0.5 * sigma, std::min(0.5 * sigma, ds)));
    if (std::abs(de) + std::abs(ds) < 1e-6) break;
  }
  // Beyond about 1.3 D the cut moments hardly change with σ: not measured. An edge with overshoot
  // (a sharpened image: a light halo outside, a dark rim inside) has m1 < m0², σ² < 0: it ends at
  // the floor of 0.05 px, sharper than any blur.
  return sigma < 1.3 * D && std::abs(off) < D ? sigma : nan;
}

// A neighbour's window, left out of the background ring: the pixels with q ≤ s² about its centre.
struct Excluded {
  Ellipse e;
  Eigen::Vector2d c;
  double s2;
};

RefinedDot refine_once(const vpImage<unsigned char>& image, const Eigen::Vector2d& centre_px,
                       const Eigen::Matrix2d& cov_px2, const RefineOptions& opt,
                       const std::vector<DotSeed>& neighbours) {
  RefinedDot out;
  Eigen::Vector2d c = centre_px;
  if (!(cov_px2.determinant() > 1e-6) || !c.allFinite()) return out;
  const Ellipse e(cov_px2);
  if (!(e.rho_min > 0.3)) return out;
  // Margins in units of the ellipse (conservative: along the minor axis).
  const double mm = opt.margin_px / e.rho_min;
  const double s_core = opt.core_scale;
  const double s_ring0 = opt.ring_inner + mm, s_ring1 = opt.ring_outer + mm;
  const double s_win = opt.inner_scale + mm;
  const int W = static_cast<int>(image.getWidth());
  const int H = static_cast<int>(image.getHeight());
  // The dot and its blurred edge must lie inside the image; the weighting window and the
  // background ring are clipped to it (what is cut is background, weight ≈ 0).
  const double win_v = (1.0 + mm) * std::sqrt(4.0 * e.A / (e.A * e.C - e.B * e.B)) + 1;
  const double win_u = (1.0 + mm) * std::sqrt(4.0 * e.C / (e.A * e.C - e.B * e.B)) + 1;
  auto inside_image = [&](const Eigen::Vector2d& p) {
    return p.x() - win_u >= 0 && p.y() - win_v >= 0 && p.x() + win_u <= W - 1 &&
           p.y() + win_v <= H - 1;
  };
  if (!inside_image(c)) return out;

  // The neighbours whose window may reach the ring (their centres nearer than the two reaches).
  thread_local std::vector<Excluded> excluded;
  excluded.clear();
  for (const DotSeed& n : neighbours) {
    if (!(n.cov_px2.determinant() > 1e-6) || !n.centre_px.allFinite()) continue;
    const Eigen::Vector2d d = n.centre_px - c;
    if (e.q(d.x(), d.y()) < 1.0) continue;  // inside this dot: the dot itself
    const Ellipse en(n.cov_px2);
    if (!(en.rho_min > 0.3)) continue;
    const double s_n = opt.inner_scale + opt.margin_px / en.rho_min;
    if (d.norm() > s_ring1 * e.rho_max + s_n * en.rho_max + 1) continue;
    excluded.push_back({en, n.centre_px, s_n * s_n});
  }
  auto in_neighbour = [&](double u, double v) {
    for (const Excluded& x : excluded)
      if (x.e.q(u - x.c.x(), v - x.c.y()) <= x.s2) return true;
    return false;
  };

  // Pass 1 (once): background plane over the ring, dark level over the core, about c. The plane
  // is refitted without ring pixels far darker than it (a neighbouring dot's blurred edge, a
  // stray mark), so that they do not tilt it.
  struct RingPx {
    float dx, dy, g;
  };
  // Reused between calls (one buffer per thread): no allocation per dot.
  thread_local std::vector<RingPx> ring;
  ring.clear();
  double dark_sum = 0, dark_n = 0;
  {
    int v0, v1;
    e.rows(c.y(), s_ring1, H - 1, v0, v1);
    const double core2 = s_core * s_core, ring02 = s_ring0 * s_ring0;
    for (int v = v0; v <= v1; ++v) {
      const double dy = v - c.y();
      int u0, u1;
      if (!e.columns(c.x(), dy, s_ring1, 0, W - 1, u0, u1)) continue;
      const unsigned char* row = image[static_cast<unsigned>(v)];
      const double qa = 0.25 * e.A, qb = 0.5 * e.B * dy, qc = 0.25 * e.C * dy * dy;
      for (int u = u0; u <= u1; ++u) {
        const double dx = u - c.x();
        const double q = (qa * dx + qb) * dx + qc;
        if (q <= core2) {
          dark_sum += row[u];
          dark_n += 1;
        } else if (q >= ring02 && (excluded.empty() || !in_neighbour(u, v))) {
          ring.push_back(
              {static_cast<float>(dx), static_cast<float>(dy), static_cast<float>(row[u])});
        }
      }
    }
  }
  if (dark_n < 1 || ring.size() < 12) return out;
  // The plane is refitted without the ring pixels far darker than it. The cut is taken about the
  // median residual with the median absolute deviation as the scale, not the rms: at strong
  // foreshortening the ring, scaled with the ellipse, reaches the blurred edges of the
  // neighbouring dots and the board's edge, so that a large part of it may be foreign; their
  // residuals (100–200 grey) inflate the rms until no cut removes them, and they tilt the plane.
  // Refitted until the set of kept pixels no longer changes.
  thread_local std::vector<float> resid, spread;
  thread_local std::vector<char> keep;
  keep.assign(ring.size(), 1);
  Eigen::Vector3d plane(0, 0, 0);
  for (int fit = 0; fit < 6; ++fit) {
    double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0, sg = 0, sgx = 0, sgy = 0;
    for (size_t i = 0; i < ring.size(); ++i) {
      if (!keep[i]) continue;
      const RingPx& p = ring[i];
      n += 1;
      sx += p.dx;
      sy += p.dy;
      sxx += p.dx * p.dx;
      sxy += p.dx * p.dy;
      syy += p.dy * p.dy;
      sg += p.g;
      sgx += p.g * p.dx;
      sgy += p.g * p.dy;
    }
    if (n < 12) return out;
    Eigen::Matrix3d ata;
    ata << n, sx, sy, sx, sxx, sxy, sy, sxy, syy;
    plane = ata.ldlt().solve(Eigen::Vector3d(sg, sgx, sgy));
    resid.resize(ring.size());
    double s2 = 0, min_resid = 1e30;
    for (size_t i = 0; i < ring.size(); ++i) {
      const RingPx& p = ring[i];
      resid[i] = static_cast<float>(p.g - (plane(0) + plane(1) * p.dx + plane(2) * p.dy));
      if (keep[i]) s2 += static_cast<double>(resid[i]) * resid[i];
      min_resid = std::min(min_resid, static_cast<double>(resid[i]));
    }
    out.background_rms = std::sqrt(s2 / n);
    // A clean ring keeps all its pixels at the first fit: the cut would change nothing.
    if (fit == 0 && plane.allFinite() && ring_is_clean(resid, min_resid)) break;
    spread = resid;
    const size_t mid = spread.size() / 2;
    std::nth_element(spread.begin(), spread.begin() + mid, spread.end());
    const double med = spread[mid];
    for (float& r : spread) r = static_cast<float>(std::abs(r - med));
    std::nth_element(spread.begin(), spread.begin() + mid, spread.end());
    const double cut = med - std::max(6.0, 4.0 * 1.4826 * spread[mid]);
    bool changed = false;
    for (size_t i = 0; i < ring.size(); ++i) {
      const char k = resid[i] >= cut ? 1 : 0;
      changed = changed || k != keep[i];
      keep[i] = k;
    }
    if (!changed) break;
  }
  const double dark = dark_sum / dark_n;
  out.contrast = plane(0) - dark;
  if (!(out.contrast >= opt.min_contrast)) return out;
  // The plane stays fixed, expressed about the first centre c0.
  const Eigen::Vector2d c0 = c;
  {
    // Pass 2: weighted moments over the window, recentred each round.
    Eigen::Matrix2d cov = cov_px2;
    for (int iter = 0; iter < std::max(1, opt.iterations); ++iter) {
      if (!inside_image(c)) return out;
      double sw = 0, su = 0, sv = 0, suu = 0, suv = 0, svv = 0;
      int w0, w1;
      e.rows(c.y(), s_win, H - 1, w0, w1);
      for (int v = w0; v <= w1; ++v) {
        const double dy = v - c.y();
        int u0, u1;
        if (!e.columns(c.x(), dy, s_win, 0, W - 1, u0, u1)) continue;
        const unsigned char* row = image[static_cast<unsigned>(v)];
        const double bg_row = plane(0) + plane(2) * (v - c0.y());
        double rw = 0, rwu = 0, rwuu = 0;
        for (int u = u0; u <= u1; ++u) {
          const double dx = u - c.x();
          const double bg = bg_row + plane(1) * (u - c0.x());
          const double w = (bg - row[u]) / (bg - dark);
          rw += w;
          rwu += w * dx;
          rwuu += w * dx * dx;
        }
        sw += rw;
        su += rwu;
        sv += rw * dy;
        suu += rwuu;
        suv += rwu * dy;
        svv += rw * dy * dy;
      }
      if (!(sw > 1.0)) return out;
      const double mu = su / sw, mv = sv / sw;
      c += Eigen::Vector2d(mu, mv);
      cov << suu / sw - mu * mu, suv / sw - mu * mv, suv / sw - mu * mv, svv / sw - mv * mv;
      out.area_px = sw;
      if (std::abs(mu) + std::abs(mv) < 1e-3) break;
    }
    out.cov_px2 = cov.determinant() > 0.25 * cov_px2.determinant() ? cov : cov_px2;
  }
  out.window_centre_px = c;
  out.plane = plane;
  out.plane_at_px = c0;
  out.dark = dark;
  if (opt.measure_edge) {
    out.edge_sigma_px = edge_sigma(image, c, out.cov_px2, plane, c0, dark, opt.margin_px);
  }
  if (opt.edge_band_px > 0) {
    // The blur not known here: the moments less the pixel's footprint only.
    const Eigen::Vector2d cb =
        band_centre(image, c, out.cov_px2, 1.0 / 12.0, plane, c0, dark, opt.edge_band_px);
    if (cb.allFinite()) c = cb;
  }
  out.centre_px = c;
  out.ok = true;
  return out;
}

}  // namespace

void RefineOptions::check() const {
  if (!(inner_scale > 0)) throw InvalidArgument("RefineOptions.inner_scale must be > 0");
  if (!(margin_px >= 0)) throw InvalidArgument("RefineOptions.margin_px must be >= 0");
  if (!(ring_inner > inner_scale && ring_outer > ring_inner))
    throw InvalidArgument(
        "RefineOptions: need inner_scale < ring_inner < ring_outer (the ring outside the window)");
  if (!(core_scale > 0 && core_scale < inner_scale))
    throw InvalidArgument("RefineOptions.core_scale must be in (0, inner_scale)");
  if (iterations < 1) throw InvalidArgument("RefineOptions.iterations must be >= 1");
  if (!(edge_band_px >= 0 && edge_band_px <= margin_px))
    throw InvalidArgument("RefineOptions.edge_band_px must be in [0, margin_px]");
  if (!(min_contrast > 0)) throw InvalidArgument("RefineOptions.min_contrast must be > 0");
}

RefinedDot refine_dot(const vpImage<unsigned char>& image, const Eigen::Vector2d& centre_px,
                      const Eigen::Matrix2d& cov_px2, const RefineOptions& opt,
                      const std::vector<DotSeed>& neighbours) {
  opt.check();
  // The background ring is placed about the seed; if the centre moved by more than a quarter of
  // the dot's minor radius the ring overlapped the dot: start again from the new centre.
  RefinedDot out = refine_once(image, centre_px, cov_px2, opt, neighbours);
  Eigen::Vector2d seed = centre_px;
  for (int restart = 0; restart < 3 && out.ok; ++restart) {
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov_px2);
    const double rho_min = 2.0 * std::sqrt(std::max(0.0, es.eigenvalues()(0)));
    if ((out.centre_px - seed).norm() <= 0.25 * rho_min) break;
    seed = out.centre_px;
    out = refine_once(image, seed, cov_px2, opt, neighbours);
  }
  return out;
}

Eigen::Vector2d edge_band_centre(const vpImage<unsigned char>& image, const RefinedDot& dot,
                                 double band_px, double edge_sigma_px) {
  if (!(band_px > 0)) throw InvalidArgument("edge_band_centre: band_px must be > 0");
  if (!dot.ok) return dot.centre_px;
  const double spread =
      std::isfinite(edge_sigma_px) ? std::max(1.0 / 12.0, edge_sigma_px * edge_sigma_px) : 1.0 / 12;
  const Eigen::Vector2d cb = band_centre(image, dot.window_centre_px, dot.cov_px2, spread,
                                         dot.plane, dot.plane_at_px, dot.dark, band_px);
  if (!cb.allFinite()) return dot.window_centre_px;
  const Eigen::Vector2d cf = edge_fit_centre(image, cb, dot.cov_px2, std::sqrt(spread), dot.plane,
                                             dot.plane_at_px, dot.dark, band_px);
  return cf.allFinite() ? cf : cb;
}

double edge_band_reach_px(const vpImage<unsigned char>& image, const RefinedDot& dot,
                          const RefineOptions& opt) {
  if (!dot.ok || !(dot.cov_px2.determinant() > 0)) return 0;
  const Eigen::Matrix2d& m = dot.cov_px2;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(m);
  const double rho_min = 2.0 * std::sqrt(std::max(0.0, es.eigenvalues()(0)));
  const Eigen::Vector2d c = dot.window_centre_px;
  const double hu = 2.0 * std::sqrt(m(0, 0)), hv = 2.0 * std::sqrt(m(1, 1));  // the ellipse's box
  const double border = std::min({c.x() - hu, image.getWidth() - 1.0 - c.x() - hu, c.y() - hv,
                                  image.getHeight() - 1.0 - c.y() - hv});
  return std::max(0.0, std::min(opt.margin_px + (opt.inner_scale - 1.0) * rho_min, border));
}

double edge_band_for_blur(double edge_sigma_px, double min_band_px) {
  return std::max(min_band_px, kEdgeBandSigmas * edge_sigma_px);
}

double blur_of_edge_sigma(double edge_sigma_px) {
  return std::sqrt(std::max(0.0, edge_sigma_px * edge_sigma_px - 1.0 / 12.0));
}

}  // namespace omni::vision
