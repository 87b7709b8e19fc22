#include "drivers/emulators/rig_camera_renderer.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <thread>

#include "core/common/error.hpp"
#include "core/sim/render.hpp"

namespace omni::drivers {
namespace {

constexpr std::size_t kNoiseTable = std::size_t{1} << 22;  // 4 M draws (16 MB)

}  // namespace

RigCameraRenderer::RigCameraRenderer(const sim::Rig& rig, int background_frames)
    : rig_(rig), rng_(rig.seed * 2654435761ULL + 17) {
  if (background_frames < 1) throw InvalidArgument("RigCameraRenderer: no background frame");
  for (int k = 0; k < background_frames; ++k) {
    backgrounds_.push_back(sim::render(rig_.main.intrinsics, rig_.main.width_px,
                                       rig_.main.height_px, {}, rig_.formation,
                                       rig_.seed * 1000003ULL + 104729ULL * k));
  }
  std::normal_distribution<float> n01(0.0f, 1.0f);
  noise_.resize(kNoiseTable);
  for (float& v : noise_) v = n01(rng_);
}

RigCameraRenderer::Window RigCameraRenderer::window_of(const Rigid3d& cam_from_target) const {
  const DotTarget& t = rig_.target;
  const double x0 = -t.margin_m, x1 = (t.cols - 1) * t.pitch_m + t.margin_m;
  const double y0 = -t.margin_m, y1 = (t.rows - 1) * t.pitch_m + t.margin_m;
  double umin = std::numeric_limits<double>::infinity(), vmin = umin, umax = -umin, vmax = -umin;
  constexpr int kSteps = 8;  // along each edge: distortion bends the board's edges
  for (int s = 0; s <= kSteps; ++s) {
    const double f = static_cast<double>(s) / kSteps;
    for (const Eigen::Vector3d& p :
         {Eigen::Vector3d(x0 + f * (x1 - x0), y0, 0), Eigen::Vector3d(x0 + f * (x1 - x0), y1, 0),
          Eigen::Vector3d(x0, y0 + f * (y1 - y0), 0), Eigen::Vector3d(x1, y0 + f * (y1 - y0), 0)}) {
      const Eigen::Vector3d q = cam_from_target * p;
      if (!(q.z() > 1e-3))
        return Window{0, 0, static_cast<int>(rig_.main.width_px) - 1,
                      static_cast<int>(rig_.main.height_px) - 1};
      const vpImagePoint ip = sim::project_point(rig_.main.intrinsics, q);
      umin = std::min(umin, ip.get_u());
      umax = std::max(umax, ip.get_u());
      vmin = std::min(vmin, ip.get_v());
      vmax = std::max(vmax, ip.get_v());
    }
  }
  const int pad = 4 + static_cast<int>(std::ceil(3.0 * rig_.formation.blur_sigma_px));
  Window w;
  w.x0 = std::max(0, static_cast<int>(std::floor(umin)) - pad);
  w.y0 = std::max(0, static_cast<int>(std::floor(vmin)) - pad);
  w.x1 =
      std::min(static_cast<int>(rig_.main.width_px) - 1, static_cast<int>(std::ceil(umax)) + pad);
  w.y1 =
      std::min(static_cast<int>(rig_.main.height_px) - 1, static_cast<int>(std::ceil(vmax)) + pad);
  return w;
}

namespace {

bool same_poses(const std::vector<std::optional<Rigid3d>>& a,
                const std::vector<std::optional<Rigid3d>>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t k = 0; k < a.size(); ++k) {
    if (a[k].has_value() != b[k].has_value()) return false;
    if (a[k] && a[k]->matrix() != b[k]->matrix()) return false;
  }
  return true;
}

}  // namespace

std::size_t RigCameraRenderer::render(const std::vector<std::optional<Rigid3d>>& samples,
                                      vpImage<unsigned char>& out) {
  out.resize(rig_.main.height_px, rig_.main.width_px);
  return render(samples, Region{0, 0, rig_.main.width_px, rig_.main.height_px}, out.bitmap);
}

std::size_t RigCameraRenderer::render(const std::vector<std::optional<Rigid3d>>& samples,
                                      const Region& region, unsigned char* dst) {
  const vpImage<unsigned char>& background = backgrounds_[next_background_];
  next_background_ = (next_background_ + 1) % backgrounds_.size();
  const unsigned w = rig_.main.width_px, h = rig_.main.height_px;
  // The background in the region, black beyond the sensor.
  for (unsigned y = 0; y < region.height; ++y) {
    unsigned char* row = dst + static_cast<std::size_t>(y) * region.width;
    const unsigned sy = region.y0 + y;
    const unsigned inside = sy < h && region.x0 < w ? std::min(region.width, w - region.x0) : 0;
    if (inside > 0) std::memcpy(row, background[sy] + region.x0, inside);
    std::memset(row + inside, 0, region.width - inside);
  }
  // The window covers the target at every instant of the exposure.
  Window win{std::numeric_limits<int>::max(), std::numeric_limits<int>::max(), -1, -1};
  int seen = 0;
  for (const auto& s : samples) {
    if (!s) continue;
    ++seen;
    const Window sw = window_of(*s);
    if (sw.empty()) continue;
    win.x0 = std::min(win.x0, sw.x0);
    win.y0 = std::min(win.y0, sw.y0);
    win.x1 = std::max(win.x1, sw.x1);
    win.y1 = std::max(win.y1, sw.y1);
  }
  if (seen == 0 || win.empty()) return 0;
  const int ww = win.x1 - win.x0 + 1, wh = win.y1 - win.y0 + 1;
  if (same_poses(samples, drawn_) && !drawn_window_.empty()) {
    ++reused_;  // the same scene: the window and its clean render are the last frame's
  } else {
    // The same camera seen through the window: the principal point moves by the window's corner.
    camera::Intrinsicsd shifted = rig_.main.intrinsics;
    shifted.u0 -= win.x0;
    shifted.v0 -= win.y0;
    sim::ImageFormation clean = rig_.formation;
    clean.noise_sigma_grey = 0;
    clean.gradient = 0;
    const float bg = static_cast<float>(rig_.formation.background);
    // Averaged over the exposure; an instant without the target (hidden) contributes background.
    sum_.assign(static_cast<std::size_t>(ww) * wh, 0.0f);
    // Rows [y0, y1) of the window, rendered as a window of their own widened by `overlap` rows
    // on each side: a pixel depends on its neighbours only through the blur, whose kernel reaches
    // 3σ, so the rows kept are the whole window's to the bit.
    const int overlap = 4 + static_cast<int>(std::ceil(3.0 * clean.blur_sigma_px));
    const auto render_rows = [&](int y0, int y1) {
      const int r0 = std::max(0, y0 - overlap), r1 = std::min(wh, y1 + overlap);
      camera::Intrinsicsd rows = shifted;
      rows.v0 -= r0;
      for (const auto& s : samples) {
        float* sum = sum_.data() + static_cast<std::size_t>(y0) * ww;
        const std::size_t n = static_cast<std::size_t>(y1 - y0) * ww;
        if (!s) {
          for (std::size_t i = 0; i < n; ++i) sum[i] += bg;
          continue;
        }
        const vpImage<unsigned char> part =
            sim::render(rows, static_cast<unsigned>(ww), static_cast<unsigned>(r1 - r0),
                        {sim::PlanarObject{*s, rig_.target}}, clean, 0);
        const unsigned char* kept = part.bitmap + static_cast<std::size_t>(y0 - r0) * ww;
        for (std::size_t i = 0; i < n; ++i) sum[i] += kept[i];
      }
    };
    // Two halves on two threads: the emulator's frame waits for its render, and a frame's
    // render is most of the time from its exposure to the client's point.
    if (wh >= 4 * overlap) {
      std::thread upper(render_rows, 0, wh / 2);
      render_rows(wh / 2, wh);
      upper.join();
    } else {
      render_rows(0, wh);
    }
    drawn_ = samples;
    drawn_window_ = win;
  }
  const float inv = 1.0f / static_cast<float>(samples.size());
  const double g = rig_.formation.gradient;
  const double du = w > 1 ? 0.5 * g / (w - 1) : 0.0, dv = h > 1 ? 0.5 * g / (h - 1) : 0.0;
  const double g0 = 1.0 - 0.5 * g;
  const float sigma = static_cast<float>(rig_.formation.noise_sigma_grey);
  std::size_t at = std::uniform_int_distribution<std::size_t>(0, noise_.size() - 1)(rng_);
  // Only the window's part inside the region is written (the noise is drawn for all of it, so
  // the image does not depend on the region).
  for (int y = 0; y < wh; ++y) {
    const int v = y + win.y0;
    const bool row_in =
        v >= static_cast<int>(region.y0) && v < static_cast<int>(region.y0 + region.height);
    unsigned char* row =
        row_in ? dst + static_cast<std::size_t>(v - region.y0) * region.width : nullptr;
    for (int x = 0; x < ww; ++x) {
      const int u = x + win.x0;
      const float gain = static_cast<float>(g0 + du * u + dv * v);
      const float value =
          sum_[static_cast<std::size_t>(y) * ww + x] * inv * gain + sigma * noise_[at];
      at = at + 1 == noise_.size() ? 0 : at + 1;
      if (row && u >= static_cast<int>(region.x0) &&
          u < static_cast<int>(region.x0 + region.width)) {
        row[u - region.x0] = static_cast<unsigned char>(std::clamp(std::lround(value), 0L, 255L));
      }
    }
  }
  return static_cast<std::size_t>(ww) * wh;
}

}  // namespace omni::drivers
