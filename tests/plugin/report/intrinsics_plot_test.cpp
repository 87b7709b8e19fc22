// The intrinsics residual plot (plugin/report/intrinsics_plot.hpp): a well-formed SVG with one
// arrow per residual, one label per image with its RMS, and the radial distortion curve with its
// marks; on ViSP's grid36 photographs calibrated as `calibrate intrinsics` does, and on a made-up
// result whose residuals are known. Written atomically: a bad path names itself and leaves nothing.
#include <unistd.h>
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <map>
#include <regex>

#include "core/calibration/intrinsics_images.hpp"
#include "core/camera/kdu_fit.hpp"
#include "core/common/error.hpp"
#include "core/io/atomic_file.hpp"
#include "plugin/report/intrinsics_plot.hpp"
#include "tests/core/calibration/testkit/grid36.hpp"

namespace fs = std::filesystem;
using namespace omni;

namespace {

struct Element {
  std::string name;
  std::map<std::string, std::string> attributes;
};

// A minimal XML reader: every tag balanced, one root element, nothing but space after it. Returns
// the elements in document order (REQUIREs on malformed input).
std::vector<Element> parse_elements(const std::string& xml) {
  std::vector<Element> out;
  std::vector<std::string> open;
  const std::regex attribute(R"re(([A-Za-z_][\w:.-]*)="([^"]*)")re");
  size_t at = 0;
  bool root_closed = false;
  while ((at = xml.find('<', at)) != std::string::npos) {
    REQUIRE_FALSE(root_closed);
    const size_t end = xml.find('>', at);
    REQUIRE(end != std::string::npos);
    const std::string tag = xml.substr(at + 1, end - at - 1);
    at = end + 1;
    REQUIRE_FALSE(tag.empty());
    if (tag[0] == '/') {
      REQUIRE_FALSE(open.empty());
      CHECK(tag.substr(1) == open.back());
      open.pop_back();
      root_closed = open.empty();
      continue;
    }
    const bool self_closing = tag.back() == '/';
    Element e;
    e.name = tag.substr(0, tag.find_first_of(" \n/"));
    for (std::sregex_iterator it(tag.begin(), tag.end(), attribute), stop; it != stop; ++it) {
      e.attributes[(*it)[1]] = (*it)[2];
    }
    if (out.empty()) CHECK(e.name == "svg");
    out.push_back(e);
    if (!self_closing) {
      open.push_back(e.name);
    } else if (open.empty()) {
      root_closed = true;
    }
  }
  CHECK(open.empty());
  CHECK(root_closed);
  return out;
}

size_t count_class(const std::vector<Element>& elements, const std::string& name,
                   const std::string& cls) {
  size_t n = 0;
  for (const Element& e : elements) {
    const auto it = e.attributes.find("class");
    if (e.name == name && it != e.attributes.end() && it->second == cls) ++n;
  }
  return n;
}

std::string text(const char* format, double v) {
  char b[64];
  std::snprintf(b, sizeof b, format, v);
  return b;
}

}  // namespace

TEST_CASE("the residual plot of grid36's calibration: an arrow per point, a label per image",
          "[intrinsics][plot]") {
  const ImageIntrinsics run =
      calibrate_intrinsics_from_images(testkit::grid36_files(), testkit::grid36_board());
  REQUIRE(run.views.size() == 4);
  const IntrinsicsResult& r = run.result;
  const std::string svg = report::intrinsics_plot_svg(run.views, r);
  const std::vector<Element> elements = parse_elements(svg);
  size_t points = 0;
  for (const IntrinsicsView& v : run.views) points += v.points.size();
  CHECK(points == 4 * 36);
  CHECK(count_class(elements, "line", "residual") == points);
  CHECK(count_class(elements, "circle", "point") == points);
  CHECK(count_class(elements, "text", "image-label") == 4);
  for (size_t v = 0; v < 4; ++v) {
    const std::string name = fs::path(run.views[v].name).filename().string();
    CHECK(svg.find(name + ": rms " + text("%.4f", r.per_image_rms_px[v]) + " px per point") !=
          std::string::npos);
  }
  const double scale = report::residual_plot_scale(run.views, r);
  CHECK(scale > 1);
  CHECK(svg.find("residuals \u00d7" + text("%g", scale)) != std::string::npos);
  // kud > 0: the model is monotonic everywhere, said in the radial plot's title, no mark.
  REQUIRE(r.camera.kud > 0);
  CHECK(svg.find("monotonic over the whole image") != std::string::npos);
  CHECK(svg.find("largest radius observed: ") != std::string::npos);
  CHECK(svg.find("monotonic radius: ") == std::string::npos);
}

TEST_CASE("the residual plot draws the residuals it is given, scaled as it says",
          "[intrinsics][plot]") {
  // A made-up result: a folding lens (kud < 0) and 3 views of 4 points, every pixel exact but
  // one, 0.5 px to the left of its projection.
  IntrinsicsResult r;
  r.camera = camera::Intrinsicsd{800, 800, 320, 240, -0.8, 0};
  r.width = 640;
  r.height = 480;
  r.kdu_fit = camera::fit_kdu(camera::Camera{"", r.camera, r.width, r.height});
  std::vector<IntrinsicsView> views;
  for (int v = 0; v < 3; ++v) {
    IntrinsicsView view;
    view.name = "dir/view <" + std::to_string(v) + "> & co.pgm";
    r.cam_from_board.push_back(make_rigid<double>(Eigen::Matrix3d::Identity(),
                                                  Eigen::Vector3d(-0.05 + 0.02 * v, -0.04, 1.0)));
    for (int p = 0; p < 4; ++p) {
      view.points.emplace_back(0.03 * (p % 2), 0.03 * (p / 2), 0);
      view.pixels.push_back(r.camera.project(r.cam_from_board.back() * view.points.back()));
    }
    r.per_image_rms_px.push_back(0);
    views.push_back(view);
  }
  views[1].pixels[2].x() -= 0.5;
  r.per_image_rms_px[1] = 0.25;
  const report::IntrinsicsPlotOptions options{20};
  CHECK(report::residual_plot_scale(views, r, options) == 20);
  CHECK(report::residual_plot_scale(views, r) == 50);  // 640 / 25 / 0.5 px = 51.2, rounded down
  const std::string svg = report::intrinsics_plot_svg(views, r, options);
  const std::vector<Element> elements = parse_elements(svg);
  CHECK(count_class(elements, "line", "residual") == 12);
  CHECK(count_class(elements, "text", "image-label") == 3);
  // Names are escaped; the label is the file's name, the tooltip the whole path.
  CHECK(svg.find("view &lt;1&gt; &amp; co.pgm: rms 0.2500 px per point, max 0.500 px") !=
        std::string::npos);
  CHECK(svg.find("<title>dir/view &lt;1&gt; &amp; co.pgm</title>") != std::string::npos);
  // The one non-zero arrow points right (to the projection), 0.5 px × 20 × 300/640 long.
  int long_arrows = 0;
  for (const Element& e : elements) {
    if (e.name != "line" || e.attributes.count("class") == 0 ||
        e.attributes.at("class") != "residual")
      continue;
    const double dx = std::stod(e.attributes.at("x2")) - std::stod(e.attributes.at("x1"));
    const double dy = std::stod(e.attributes.at("y2")) - std::stod(e.attributes.at("y1"));
    if (std::hypot(dx, dy) < 0.02) continue;
    ++long_arrows;
    CHECK(dx == Approx(0.5 * 20 * 300 / 640).margin(0.02));
    CHECK(dy == Approx(0).margin(0.02));
  }
  CHECK(long_arrows == 1);
  // The model folds inside the image: the monotonic radius is marked.
  REQUIRE(r.kdu_fit.monotonic_radius_px < 400);
  CHECK(svg.find(text("monotonic radius: %.1f px", r.kdu_fit.monotonic_radius_px)) !=
        std::string::npos);
}

TEST_CASE("the residual plot is written atomically; a bad path is named and leaves nothing",
          "[intrinsics][plot]") {
  IntrinsicsResult r;
  r.camera = camera::Intrinsicsd{500, 500, 160, 120, 0, 0};
  r.width = 320;
  r.height = 240;
  r.kdu_fit.monotonic_radius_px = std::numeric_limits<double>::infinity();
  const fs::path dir = fs::temp_directory_path() / ("omni_plot_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string good = (dir / "p.svg").string();
  report::write_intrinsics_plot(good, {}, r);
  CHECK(io::read_file(good) == report::intrinsics_plot_svg({}, r));
  const std::string bad = (dir / "missing" / "p.svg").string();
  try {
    report::write_intrinsics_plot(bad, {}, r);
    FAIL("no error for " << bad);
  } catch (const Error& e) {
    CHECK(std::string(e.what()).find(bad) != std::string::npos);
  }
  CHECK_FALSE(fs::exists(dir / "missing"));
  CHECK(std::distance(fs::directory_iterator(dir), fs::directory_iterator()) == 1);
  fs::remove_all(dir);
}
