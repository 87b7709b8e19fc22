// Image files: the header is read and the declared size checked before any pixel is decoded
// (issue 17 item 7b); headers of every supported format; refusals name the file and the cause.
#include <catch2/catch.hpp>
#include <cstdlib>
#include <string>

#include "core/common/error.hpp"
#include "core/io/atomic_file.hpp"
#include "core/vision/image_file.hpp"
#include "tests/support/test_files.hpp"
#include "tests/support/thrown.hpp"

using namespace omni;
using namespace omni::vision;

namespace {

std::string fuzz_dir(const std::string& rel) { return test::source_path("tests/fuzz/" + rel); }

FormatError decode_error(const std::string& path, const camera::Camera* camera) {
  return test::format_error(path,
                            [&] { (void)decode_grey_image(path, io::read_file(path), camera); });
}

}  // namespace

TEST_CASE("a small file declaring a huge image is refused by its header", "[files][image]") {
  // The reproducer: a 196-byte PNG whose IHDR declares 30000 x 30000 px (900 MB decoded).
  const std::string path = fuzz_dir("regressions/image/png-declares-30000x30000.png");
  const ImageHeader h = read_image_header(path, io::read_file(path));
  CHECK(h.format == "png");
  CHECK(h.width == 30000);
  CHECK(h.height == 30000);
  camera::Camera camera;
  camera.name = "main";
  camera.width = 2592;
  camera.height = 1944;
  // Against the camera: the size error, not a decoding error after decoding.
  const FormatError with_camera = decode_error(path, &camera);
  CHECK(with_camera.file() == path);
  CHECK(with_camera.field() == "size");
  CHECK_THAT(with_camera.what(), Catch::Contains("30000x30000") && Catch::Contains("2592x1944"));
  CHECK_THROWS_MATCHES(read_grey_image(path, camera), FormatError,
                       Catch::Matchers::Predicate<FormatError>(
                           [](const FormatError& e) { return e.field() == "size"; }));
  // Without a camera: more than kMaxImagePixels.
  const FormatError alone = decode_error(path, nullptr);
  CHECK(alone.field() == "size");
  CHECK_THAT(alone.what(), Catch::Contains(std::to_string(kMaxImagePixels)));
}

TEST_CASE("headers of every supported format, and the decoded image agrees", "[files][image]") {
  for (const char* name : {"grey.pgm", "grey16.pgm", "colour.ppm", "grey.png", "grey16.png",
                           "colour.png", "grey.jpg", "colour.jpg", "progressive.jpg"}) {
    const std::string path = fuzz_dir(std::string("corpus/image/") + name);
    INFO(path);
    const std::string bytes = io::read_file(path);
    const ImageHeader h = read_image_header(path, bytes);
    CHECK(h.width == 32);
    CHECK(h.height == 24);
    camera::Camera camera;
    camera.width = 32;
    camera.height = 24;
    const auto img = decode_grey_image(path, bytes, &camera);
    CHECK(img.getWidth() == 32);
    CHECK(img.getHeight() == 24);
    camera.width = 33;
    CHECK_THROWS_AS(decode_grey_image(path, bytes, &camera), FormatError);
  }
}

TEST_CASE("malformed headers are typed errors naming the header", "[files][image]") {
  const auto header_error = [](const std::string& bytes) {
    try {
      (void)read_image_header("x", bytes);
    } catch (const FormatError& e) {
      return std::string(e.field()) + ": " + e.what();
    }
    return std::string("accepted");
  };
  const std::string png_sig = "\x89PNG\r\n\x1a\n";
  CHECK_THAT(header_error(png_sig + "short"), Catch::Contains("header"));
  CHECK_THAT(header_error(png_sig + std::string("\0\0\0\x0dIHDR", 8) + std::string(17, '\0')),
             Catch::Contains("width or height"));
  CHECK_THAT(header_error(std::string("\xff\xd8\xff\xda\x00\x02", 6)),
             Catch::Contains("no frame header"));
  CHECK_THAT(header_error(std::string("\xff\xd8\xff\xe0\x00\x01", 6)),
             Catch::Contains("segment length"));
  CHECK_THAT(header_error(std::string("\xff\xd8\xff\xc0\x00\x11\x08\x00\x00\x00\x10", 11)),
             Catch::Contains("width or height is 0"));
  CHECK_THAT(header_error("P5\n0 10\n255\n"), Catch::Contains("header"));
  CHECK_THAT(header_error("BM not supported"), Catch::Contains("unknown format"));
  CHECK_THAT(header_error(""), Catch::Contains("empty"));
}
