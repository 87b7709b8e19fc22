// The recorded-sequence format: writer/reader round trip and the reader's validation.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/common/error.hpp"
#include "core/io/atomic_file.hpp"
#include "core/io/sequence.hpp"
#include "tests/support/test_files.hpp"

namespace fs = std::filesystem;
using omni::FormatError;
using omni::io::SequenceFrame;

namespace {

std::string fresh_dir(const std::string& name) {
  return omni::test::fresh_dir("omni_seq_", name).string();
}

void touch(const std::string& path, const std::string& content = "P5\n1 1\n255\n\x80") {
  std::ofstream(path, std::ios::binary) << content;
}

SequenceFrame frame(int index, const std::string& image) {
  SequenceFrame f;
  f.index = index;
  f.step = index / 2;
  f.camera = index % 2 == 0 ? "main" : "aux1";
  f.image = image;
  f.time_s = 0.2 * index;
  f.pan_reading_rad = 0.1234567 * index - 1.0;
  f.tilt_reading_rad = -0.0123 * index;
  f.tag = "axis1";
  if (index == 1) {
    omni::io::FrameTruth t;
    t.pan_rad = 0.5;
    t.tilt_rad = -0.25;
    t.ref_from_cam = omni::make_rigid<double>(
        Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).matrix(),
        Eigen::Vector3d(0.01, -0.02, 0.03));
    omni::io::ObjectTruth o;
    o.name = "target";
    o.kind = "dot_target";
    o.cam_from_object = omni::make_rigid<double>(
        Eigen::AngleAxisd(3.1, Eigen::Vector3d(0, 1, 0.2).normalized()).matrix(),
        Eigen::Vector3d(0.1, 0.2, 1.5));
    o.reference_point_in_ref_m = {0.123456789, -0.5, 2.25};
    o.fully_in_view = false;
    t.objects.push_back(o);
    f.truth = t;
  }
  return f;
}

// Writes a valid 3-frame sequence in `dir`.
void write_sample(const std::string& dir) {
  touch(dir + "/camera_main.xml", "<root/>");
  touch(dir + "/camera_aux1.xml", "<root/>");
  omni::io::SequenceInfo info;
  info.name = "sample";
  info.cameras = {{"main", "camera_main.xml"}, {"aux1", "camera_aux1.xml"}};
  info.provenance = {{"seed", 7}};
  omni::io::SequenceWriter w(dir, info, 2);
  for (int i = 0; i < 3; ++i) {
    const std::string image = "img" + std::to_string(i) + ".pgm";
    touch(dir + "/" + image);
    w.add_frame(frame(i, image));
  }
  w.finish();
}

// Applies `edit` to the parsed manifest and writes it back.
template <typename Edit>
void edit_manifest(const std::string& dir, Edit edit) {
  const std::string path = dir + "/manifest.json";
  nlohmann::json doc = nlohmann::json::parse(omni::io::read_file(path));
  edit(doc);
  omni::io::write_file_atomic(path, doc.dump(1));
}

// Runs read_sequence and returns the FormatError it must throw.
FormatError read_error(const std::string& dir) {
  try {
    omni::io::read_sequence(dir);
  } catch (const FormatError& e) {
    return e;
  }
  FAIL("read_sequence accepted a bad manifest");
  return FormatError("", "", "");
}

}  // namespace

TEST_CASE("sequence round trip keeps every field", "[io][sequence]") {
  const std::string dir = fresh_dir("roundtrip");
  write_sample(dir);
  const omni::io::Sequence s = omni::io::read_sequence(dir);
  CHECK(s.info.name == "sample");
  CHECK(s.info.cameras.at("aux1") == "camera_aux1.xml");
  CHECK(s.info.provenance.at("seed") == 7);
  REQUIRE(s.frames.size() == 3);
  for (int i = 0; i < 3; ++i) {
    const SequenceFrame want = frame(i, "img" + std::to_string(i) + ".pgm");
    const SequenceFrame& got = s.frames[i];
    CHECK(got.index == want.index);
    CHECK(got.step == want.step);
    CHECK(got.camera == want.camera);
    CHECK(got.image == want.image);
    CHECK(got.tag == want.tag);
    CHECK(got.time_s == want.time_s);
    // degrees in the file: one multiplication and one division of rounding
    CHECK(std::abs(got.pan_reading_rad - want.pan_reading_rad) < 1e-15);
    CHECK(std::abs(got.tilt_reading_rad - want.tilt_reading_rad) < 1e-15);
    CHECK(got.truth.has_value() == want.truth.has_value());
  }
  const auto& t = *s.frames[1].truth;
  const SequenceFrame want_frame = frame(1, "img1.pgm");
  const auto& want = *want_frame.truth;
  CHECK(std::abs(t.pan_rad - 0.5) < 1e-15);
  CHECK(t.ref_from_cam.matrix().isApprox(want.ref_from_cam.matrix(), 1e-14));
  REQUIRE(t.objects.size() == 1);
  CHECK(t.objects[0].name == "target");
  CHECK(t.objects[0].kind == "dot_target");
  CHECK_FALSE(t.objects[0].fully_in_view);
  // near-π rotation survives the angle-axis encoding
  CHECK((t.objects[0].cam_from_object.matrix() - want.objects[0].cam_from_object.matrix())
            .cwiseAbs()
            .maxCoeff() < 1e-13);
  CHECK((t.objects[0].reference_point_in_ref_m - want.objects[0].reference_point_in_ref_m).norm() <
        1e-15);
}

TEST_CASE("sequence writer refuses frames whose image is not written yet", "[io][sequence]") {
  const std::string dir = fresh_dir("writer");
  touch(dir + "/camera_main.xml", "<root/>");
  omni::io::SequenceInfo info;
  info.cameras = {{"main", "camera_main.xml"}};
  omni::io::SequenceWriter w(dir, info);
  CHECK_THROWS_AS(w.add_frame(frame(0, "absent.pgm")), omni::InvalidArgument);
  touch(dir + "/a.pgm");
  SequenceFrame f = frame(0, "a.pgm");
  w.add_frame(f);
  CHECK_THROWS_AS(w.add_frame(f), omni::InvalidArgument);  // index not increasing
  f.index = 5;
  f.camera = "aux9";
  CHECK_THROWS_AS(w.add_frame(f), omni::InvalidArgument);  // unknown camera
  f.camera = "main";
  f.pan_reading_rad = std::nan("");
  CHECK_THROWS_AS(w.add_frame(f), omni::InvalidArgument);
  w.finish();
  CHECK(omni::io::read_sequence(dir).frames.size() == 1);
  omni::io::SequenceInfo no_camera_file;
  no_camera_file.cameras = {{"main", "nope.xml"}};
  CHECK_THROWS_AS(omni::io::SequenceWriter(dir, no_camera_file), omni::InvalidArgument);
}

TEST_CASE("bad manifests give FormatError naming file, frame and field", "[io][sequence]") {
  const std::string dir = fresh_dir("bad");
  const std::string manifest = dir + "/manifest.json";

  SECTION("missing image") {
    write_sample(dir);
    fs::remove(dir + "/img2.pgm");
    const FormatError e = read_error(dir);
    CHECK(e.file() == manifest);
    CHECK(e.field() == "frames[2].image");
    CHECK_THAT(e.what(), Catch::Contains("frame index 2") && Catch::Contains("img2.pgm"));
  }
  SECTION("angle that is not a number") {
    write_sample(dir);
    edit_manifest(dir, [](nlohmann::json& d) { d["frames"][0]["pan_deg"] = nullptr; });
    const FormatError e = read_error(dir);
    CHECK(e.file() == manifest);
    CHECK(e.field() == "frames[0].pan_deg");
    CHECK_THAT(e.what(), Catch::Contains("frame index 0"));
  }
  SECTION("NaN written as a string") {
    write_sample(dir);
    edit_manifest(dir, [](nlohmann::json& d) { d["frames"][1]["tilt_deg"] = "NaN"; });
    const FormatError e = read_error(dir);
    CHECK(e.field() == "frames[1].tilt_deg");
    CHECK_THAT(e.what(), Catch::Contains("frame index 1"));
  }
  SECTION("no frames (issue 17 item 8: a failed recording read as 0 frames measured)") {
    write_sample(dir);
    edit_manifest(dir, [](nlohmann::json& d) { d["frames"] = nlohmann::json::array(); });
    const FormatError e = read_error(dir);
    CHECK(e.file() == manifest);
    CHECK(e.field() == "frames");
    CHECK_THAT(e.what(), Catch::Contains("no frames"));
  }
  SECTION("wrong version") {
    write_sample(dir);
    edit_manifest(dir, [](nlohmann::json& d) { d["version"] = 2; });
    const FormatError e = read_error(dir);
    CHECK(e.file() == manifest);
    CHECK(e.field() == "version");
  }
  SECTION("wrong format") {
    write_sample(dir);
    edit_manifest(dir, [](nlohmann::json& d) { d["format"] = "omnimeter.rig"; });
    CHECK(read_error(dir).field() == "format");
  }
  SECTION("truncated JSON") {
    write_sample(dir);
    const std::string text = omni::io::read_file(manifest);
    omni::io::write_file_atomic(manifest, text.substr(0, text.size() / 2));
    const FormatError e = read_error(dir);
    CHECK(e.file() == manifest);
    CHECK_THAT(e.what(), Catch::Contains("byte"));
  }
  SECTION("unknown camera") {
    write_sample(dir);
    edit_manifest(dir, [](nlohmann::json& d) { d["frames"][1]["camera"] = "aux7"; });
    CHECK(read_error(dir).field() == "frames[1].camera");
  }
  SECTION("decreasing index") {
    write_sample(dir);
    edit_manifest(dir, [](nlohmann::json& d) { d["frames"][2]["index"] = 0; });
    const FormatError e = read_error(dir);
    CHECK(e.field() == "frames[2].index");
  }
  SECTION("missing camera file") {
    write_sample(dir);
    fs::remove(dir + "/camera_aux1.xml");
    CHECK(read_error(dir).field() == "cameras.aux1");
  }
  SECTION("bad truth field") {
    write_sample(dir);
    edit_manifest(
        dir, [](nlohmann::json& d) { d["frames"][1]["truth"]["objects"][0]["fully_in_view"] = 3; });
    const FormatError e = read_error(dir);
    CHECK(e.field() == "frames[1].truth.objects[0].fully_in_view");
    CHECK_THAT(e.what(), Catch::Contains("frame index 1"));
  }
  SECTION("no manifest") { CHECK(read_error(dir).file() == manifest); }
}
