// The emulated rig's renderer (drivers/emulators/rig_camera_renderer.hpp): without noise and
// gradient its frame is core/sim's render of the whole frame, pixel for pixel (the window, its two
// halves rendered on two threads); a region of the sensor holds exactly the whole frame's pixels
// there (black beyond the sensor); a frame whose scene did not change reuses the last clean render
// and is the same image a fresh render gives.
#include <catch2/catch.hpp>

#include <algorithm>
#include <string>
#include <vector>

#include "core/sim/render.hpp"
#include "core/sim/rig.hpp"
#include "drivers/emulators/rig_camera_renderer.hpp"

using namespace omni;
using namespace omni::drivers;

namespace {

struct Scene {
  sim::Rig rig = sim::load_rig(sim::default_share_dir() + "/rigs/paper-2024.json");
  std::vector<std::optional<Rigid3d>> still() const {
    const Rigid3d cam_from_target =
        rig.stage.ref_from_cam(0, 0).inverse() * rig.static_target(rig.link_target).ref_from_target;
    return {cam_from_target, cam_from_target};
  }
  std::vector<std::optional<Rigid3d>> moved() const {
    std::vector<std::optional<Rigid3d>> s = still();
    for (auto& p : s) p->translation().x() += 2e-3;
    return s;
  }
};

bool same_pixels(const vpImage<unsigned char>& a, const vpImage<unsigned char>& b) {
  return a.getWidth() == b.getWidth() && a.getHeight() == b.getHeight() &&
         std::equal(a.bitmap, a.bitmap + a.getSize(), b.bitmap);
}

}  // namespace

TEST_CASE("without noise and gradient the frame is core/sim's render of the whole frame",
          "[emulators]") {
  Scene scene;
  scene.rig.formation.noise_sigma_grey = 0;
  scene.rig.formation.gradient = 0;
  for (const double blur : {0.6, 1.3}) {
    scene.rig.formation.blur_sigma_px = blur;
    RigCameraRenderer renderer(scene.rig);
    vpImage<unsigned char> frame;
    const auto poses = scene.still();
    REQUIRE(renderer.render(poses, frame) > 0);
    const vpImage<unsigned char> whole =
        sim::render(scene.rig.main.intrinsics, scene.rig.main.width_px, scene.rig.main.height_px,
                    {sim::PlanarObject{*poses.front(), scene.rig.target}}, scene.rig.formation, 0);
    INFO("blur " << blur << " px");
    CHECK(same_pixels(frame, whole));
  }
}

TEST_CASE("a region of the sensor holds the whole frame's pixels there, black beyond it",
          "[emulators]") {
  const Scene scene;
  RigCameraRenderer whole(scene.rig), part(scene.rig);  // the same seed: the same draws
  vpImage<unsigned char> full;
  REQUIRE(whole.render(scene.still(), full) > 0);
  const unsigned w = scene.rig.main.width_px, h = scene.rig.main.height_px;
  // A region straddling the sensor's right and bottom edges, and the target's window.
  const RigCameraRenderer::Region region{w / 3, h / 3, w - w / 3 + 16, h - h / 3 + 8};
  std::vector<unsigned char> pixels(static_cast<std::size_t>(region.width) * region.height, 7);
  REQUIRE(part.render(scene.still(), region, pixels.data()) > 0);
  std::size_t differ = 0, not_black = 0;
  for (unsigned y = 0; y < region.height; ++y) {
    for (unsigned x = 0; x < region.width; ++x) {
      const unsigned char v = pixels[static_cast<std::size_t>(y) * region.width + x];
      const unsigned u = region.x0 + x, r = region.y0 + y;
      if (u < w && r < h) {
        differ += v != full[r][u];
      } else {
        not_black += v != 0;
      }
    }
  }
  CHECK(differ == 0);
  CHECK(not_black == 0);
}

TEST_CASE("an unchanged scene reuses the last render and gives the image a fresh render gives",
          "[emulators]") {
  const Scene scene;
  RigCameraRenderer reusing(scene.rig), fresh(scene.rig);
  vpImage<unsigned char> a1, a2, b1, b2;
  reusing.render(scene.still(), a1);
  reusing.render(scene.still(), a2);  // the same poses: reused
  CHECK(reusing.reused() == 1);
  fresh.render(scene.moved(), b1);
  fresh.render(scene.still(), b2);  // drawn anew, with the same background and noise draws
  CHECK(fresh.reused() == 0);
  CHECK(same_pixels(a2, b2));
  CHECK(!same_pixels(a1, a2));  // another frame: another background and fresh noise
  fresh.render(scene.moved(), b1);
  CHECK(fresh.reused() == 0);  // the scene changed
}
