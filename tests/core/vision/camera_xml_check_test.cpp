// Camera XML is validated before ViSP's reader sees it (issue 17 item 2): structure, known model
// names, numeric fields; every refusal a FormatError naming the file, the element path and line.
#include <catch2/catch.hpp>
#include <cstdlib>
#include <string>

#include "core/common/error.hpp"
#include "core/io/atomic_file.hpp"
#include "core/vision/camera_xml_check.hpp"
#include "tests/support/test_files.hpp"

using omni::FormatError;
using omni::vision::check_camera_xml;

namespace {

using omni::test::source_path;

// The error check_camera_xml gives for `text`, as "field: what".
std::string refusal(const std::string& text) {
  try {
    check_camera_xml("cam.xml", text);
  } catch (const FormatError& e) {
    CHECK(e.file() == "cam.xml");
    return e.field() + " | " + e.what();
  }
  return "accepted";
}

std::string camera(const std::string& models, const std::string& size =
                                                  "<image_width>640</image_width>"
                                                  "<image_height>480</image_height>") {
  return "<?xml version=\"1.0\"?>\n<root>\n<camera><name>c</name>" + size + models +
         "</camera>\n</root>\n";
}

const std::string kWith =
    "<model><type>perspectiveProjWithDistortion</type><px>600</px><py>600</py><u0>320</u0>"
    "<v0>240</v0><kud>0.1</kud><kdu>-0.1</kdu></model>";

}  // namespace

TEST_CASE("the project's camera files pass the check", "[files][camera]") {
  for (const char* rel :
       {"share/cameras/paper-2024-main.xml", "tests/fuzz/corpus/camera_xml/simulated-main.xml",
        "tests/fuzz/corpus/camera_xml/simulated-aux1.xml"}) {
    INFO(rel);
    CHECK_NOTHROW(check_camera_xml(rel, omni::io::read_file(source_path(rel))));
  }
  CHECK(refusal(camera(kWith)) == "accepted");
}

TEST_CASE("a Kannala-Brandt model block is refused before ViSP reads it", "[files][camera]") {
  // The reproducer: the reference camera with a third model block of another ViSP model.
  const std::string path =
      source_path("tests/fuzz/regressions/camera_xml/kannala-brandt-model.xml");
  try {
    check_camera_xml(path, omni::io::read_file(path));
    FAIL("accepted");
  } catch (const FormatError& e) {
    CHECK(e.file() == path);
    CHECK(e.field() == "camera[0].model[2].type");
    CHECK_THAT(e.what(),
               Catch::Contains("ProjWithKannalaBrandtDistortion") && Catch::Contains("line 28"));
  }
}

TEST_CASE("structure, names and numbers of a camera file are checked", "[files][camera]") {
  using Catch::Contains;
  CHECK_THAT(refusal(camera(kWith, "<image_width>640</image_width>")),
             Contains("camera[0].image_height") && Contains("missing"));
  CHECK_THAT(refusal(camera(kWith, "<image_width>0</image_width><image_height>4</image_height>")),
             Contains("camera[0].image_width"));
  CHECK_THAT(refusal(camera(kWith,
                            "<image_width>4294967297</image_width>"
                            "<image_height>4</image_height>")),
             Contains("camera[0].image_width"));
  CHECK_THAT(refusal(camera("")), Contains("camera[0].model") && Contains("no <model>"));
  std::string bad = kWith;
  CHECK_THAT(refusal(camera(bad.replace(bad.find("<px>600"), 7, "<px>-60"))),
             Contains("camera[0].model[0].px") && Contains("positive"));
  bad = kWith;
  CHECK_THAT(refusal(camera(bad.replace(bad.find("0.1</kud>"), 3, "abc"))),
             Contains("camera[0].model[0].kud"));
  bad = kWith;
  CHECK_THAT(refusal(camera(bad.replace(bad.find("0.1</kud>"), 3, "1e400"))),
             Contains("camera[0].model[0].kud"));
  bad = kWith;
  CHECK_THAT(
      refusal(camera(bad.replace(bad.find("<kdu>"), std::string("<kdu>-0.1</kdu>").size(), ""))),
      Contains("camera[0].model[0].kdu") && Contains("missing"));
  CHECK_THAT(refusal(camera(kWith + "<lens>x</lens>")), Contains("camera[0].lens"));
  CHECK_THAT(refusal("<root></root>"), Contains("no <camera>"));
  CHECK_THAT(refusal("<cameras/>"), Contains("expected <root>"));
}

TEST_CASE("only a strict subset of XML is read", "[files][camera]") {
  using Catch::Contains;
  CHECK_THAT(refusal("<!DOCTYPE root [<!ENTITY x \"y\">]><root/>"), Contains("line 1"));
  std::string cdata = camera(kWith);
  CHECK_THAT(refusal(cdata.insert(cdata.find("<camera>") + 8, "<![CDATA[x]]>")), Contains("CDATA"));
  CHECK_THAT(refusal("<root><camera>&bogus;</camera></root>"), Contains("entity"));
  CHECK_THAT(refusal("<root a=\"1\"></root>"), Contains("attributes"));
  CHECK_THAT(refusal("<root>\n<camera>\n</root>"), Contains("line 3") && Contains("closes"));
  CHECK_THAT(refusal("<root><!-- no end"), Contains("unterminated comment"));
  CHECK_THAT(refusal(std::string(100, '<')), Contains("name"));
  std::string deep;
  for (int i = 0; i < 40; ++i) deep += "<a>";
  CHECK_THAT(refusal(deep), Contains("nested deeper"));
  CHECK_THAT(refusal(std::string(2 << 20, ' ')), Contains("larger than"));
  CHECK_THAT(refusal(camera(kWith) + "<root/>"), Contains("after the root"));
}
