// Grey image reading with typed errors (see image_file.hpp).
#include "core/vision/image_file.hpp"

#include <cctype>
#include <cstring>
#include <opencv2/imgcodecs.hpp>
#include <vector>

#include "core/common/error.hpp"
#include "core/io/atomic_file.hpp"

namespace omni::vision {
namespace {

// Parses a binary netpbm header ("P5"/"P6", width, height, maxval, one whitespace); returns the
// byte count the pixel data need, or throws.
size_t netpbm_payload(const std::string& path, const std::string& bytes, size_t& header_end) {
  size_t pos = 2;
  long vals[3] = {0, 0, 0};
  for (long& v : vals) {
    while (pos < bytes.size()) {
      if (bytes[pos] == '#') {
        while (pos < bytes.size() && bytes[pos] != '\n') ++pos;
      } else if (std::isspace(static_cast<unsigned char>(bytes[pos]))) {
        ++pos;
      } else {
        break;
      }
    }
    if (pos >= bytes.size() || !std::isdigit(static_cast<unsigned char>(bytes[pos])))
      throw FormatError(path, "header", "truncated or malformed PGM/PPM header");
    while (pos < bytes.size() && std::isdigit(static_cast<unsigned char>(bytes[pos]))) {
      v = v * 10 + (bytes[pos] - '0');
      if (v > 1000000) throw FormatError(path, "header", "PGM/PPM header value out of range");
      ++pos;
    }
  }
  if (pos >= bytes.size()) throw FormatError(path, "header", "truncated PGM/PPM header");
  header_end = pos + 1;
  if (vals[0] <= 0 || vals[1] <= 0 || vals[2] <= 0 || vals[2] > 65535)
    throw FormatError(path, "header", "PGM/PPM width, height or maxval invalid");
  const size_t channels = bytes[1] == '6' ? 3 : 1;
  const size_t depth = vals[2] > 255 ? 2 : 1;
  return static_cast<size_t>(vals[0]) * static_cast<size_t>(vals[1]) * channels * depth;
}

void check_complete(const std::string& path, const std::string& bytes) {
  if (bytes.size() >= 2 && bytes[0] == 'P' && (bytes[1] == '5' || bytes[1] == '6')) {
    size_t header_end = 0;
    const size_t need = netpbm_payload(path, bytes, header_end);
    if (bytes.size() < header_end + need)
      throw FormatError(path, "",
                        "truncated image: " + std::to_string(bytes.size() - header_end) + " of " +
                            std::to_string(need) + " pixel bytes present");
    return;
  }
  static const unsigned char png_sig[8] = {0x89, 'P', 'N', 'G', 0x0d, 0x0a, 0x1a, 0x0a};
  if (bytes.size() >= 8 && std::memcmp(bytes.data(), png_sig, 8) == 0) {
    if (bytes.size() < 20 || bytes.compare(bytes.size() - 8, 4, "IEND") != 0)
      throw FormatError(path, "", "truncated PNG: no IEND chunk at the end");
    return;
  }
  if (bytes.size() >= 2 && static_cast<unsigned char>(bytes[0]) == 0xff &&
      static_cast<unsigned char>(bytes[1]) == 0xd8) {
    // Allow trailing padding after EOI (some cameras append zeros).
    size_t end = bytes.size();
    while (end > 2 && bytes[end - 1] == '\0') --end;
    if (end < 4 || static_cast<unsigned char>(bytes[end - 2]) != 0xff ||
        static_cast<unsigned char>(bytes[end - 1]) != 0xd9)
      throw FormatError(path, "", "truncated JPEG: no end-of-image marker");
  }
}

}  // namespace

vpImage<unsigned char> read_grey_image(const std::string& path) {
  const std::string bytes = io::read_file(path);  // FormatError if it cannot be opened
  if (bytes.empty()) throw FormatError(path, "", "empty image file");
  check_complete(path, bytes);
  cv::Mat mat;
  try {
    const std::vector<unsigned char> buf(bytes.begin(), bytes.end());
    mat = cv::imdecode(buf, cv::IMREAD_GRAYSCALE);
  } catch (const cv::Exception& e) {
    throw FormatError(path, "", std::string("cannot decode image: ") + e.what());
  }
  if (mat.empty() || mat.type() != CV_8UC1)
    throw FormatError(path, "", "cannot decode image (unknown format or corrupt data)");
  vpImage<unsigned char> out(static_cast<unsigned>(mat.rows), static_cast<unsigned>(mat.cols));
  for (int r = 0; r < mat.rows; ++r)
    std::memcpy(out[static_cast<unsigned>(r)], mat.ptr(r), static_cast<size_t>(mat.cols));
  return out;
}

vpImage<unsigned char> read_grey_image(const std::string& path, const CameraModel& camera) {
  auto img = read_grey_image(path);
  check_image_size(camera, img.getWidth(), img.getHeight(), path);
  return img;
}

}  // namespace omni::vision
