// The emulated rig's camera image, made fast enough for real time (docs/drivers.md "The emulated
// rig"). core/sim's renderer spends most of a 5-Mpixel frame on the whole-image passes (the
// illumination gradient and the sensor noise: ≈ 40 of 68 ms here), while the target covers a small
// window. So:
//   - the background is one of a few frames core/sim rendered without objects at start-up (the
//     renderer's own gradient and noise), used in turn;
//   - the target is rendered by core/sim in its window only (the intrinsics shifted by the
//     window's corner, which leaves every pixel's ray unchanged), with no gradient and no noise,
//     at each instant of the exposure; the renders are averaged (motion blur);
//   - inside the window that clean image gets the gradient factor of the full image (core/sim's:
//     1 − g/2 at pixel (0, 0) to 1 + g/2 at (w−1, h−1), linear in u and v) and fresh Gaussian noise
//     of the rig's σ (drawn from a large pre-drawn table at a random offset), then rounding,
//     i.e. what core/sim does to every pixel, in the same order (the clean window comes back
//     rounded to 8 bits once already: 0.3 grey levels rms more, beside the rig's 2 of noise).
// Outside the window the pixels are the background frame's. Deterministic for a given seed.
//
// The frame is written straight into the client's region of the sensor (the GigE buffer), and a
// scene that has not changed since the last frame (the same poses at every instant: a still stage
// stands on a PTU step) reuses the last clean render; only the noise is drawn again.
#pragma once

#include <visp3/core/vpImage.h>

#include <cstdint>
#include <optional>
#include <random>
#include <vector>

#include "core/geometry/rigid.hpp"
#include "core/sim/rig.hpp"

namespace omni::drivers {

class RigCameraRenderer {
 public:
  /// Renders `background_frames` background frames of `rig`'s main camera now.
  explicit RigCameraRenderer(const sim::Rig& rig, int background_frames = 4);

  /// A region of the sensor [px]; the part of it outside the camera's image is black.
  struct Region {
    unsigned x0 = 0, y0 = 0, width = 0, height = 0;
  };

  /// The frame of an exposure in which the target's pose in the camera took the values `samples`
  /// (evenly spread over the exposure; nullopt while not in view or hidden), its pixels in
  /// `region` written to `dst` (8 bits, row after row, `region.width` per row). Returns the
  /// target window's pixel count (0: no target drawn).
  std::size_t render(const std::vector<std::optional<Rigid3d>>& cam_from_target_samples,
                     const Region& region, unsigned char* dst);
  /// The same for the whole image, into `out` (resized to the camera).
  std::size_t render(const std::vector<std::optional<Rigid3d>>& cam_from_target_samples,
                     vpImage<unsigned char>& out);
  /// Frames whose clean render was reused (the scene unchanged since the frame before).
  std::uint64_t reused() const { return reused_; }

 private:
  struct Window {
    int x0 = 0, y0 = 0, x1 = -1, y1 = -1;
    bool empty() const { return x1 < x0 || y1 < y0; }
  };
  /// The image box of the target's board at `cam_from_target`, widened for the defocus blur.
  Window window_of(const Rigid3d& cam_from_target) const;

  sim::Rig rig_;
  std::vector<vpImage<unsigned char>> backgrounds_;
  std::size_t next_background_ = 0;
  std::vector<float> noise_;  ///< N(0, 1) draws, a table read at random offsets
  std::mt19937_64 rng_;
  std::vector<float> sum_;  ///< the clean render of `drawn_` over `drawn_window_`, averaged
  std::vector<std::optional<Rigid3d>> drawn_;
  Window drawn_window_;
  std::uint64_t reused_ = 0;
};

}  // namespace omni::drivers
