// The project's JSON reading: every error is a FormatError naming the file, the field and (for
// bad JSON) the byte; never the JSON library's own exception (issue 17 item 1).
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "core/common/error.hpp"
#include "core/io/atomic_file.hpp"
#include "core/io/json_file.hpp"
#include "tests/support/test_files.hpp"
#include "tests/support/thrown.hpp"

using omni::FormatError;
using omni::io::JsonFile;

namespace {

using omni::test::source_dir;

std::string scratch(const std::string& name, const std::string& content) {
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("omni_json_" + std::to_string(::getpid()) + "_" + name))
                               .string();
  omni::io::write_file_atomic(path, content);
  return path;
}

FormatError load_error(const std::string& path, const std::string& format) {
  return omni::test::format_error(path, [&] { (void)JsonFile::load(path, format, 1); });
}

}  // namespace

TEST_CASE("a number no double holds names the file, the field and the byte", "[io][json]") {
  // The reproducers of issue 17 item 1, one per loader (also replayed by the fuzz harnesses).
  struct Case {
    const char* file;
    const char* format;
    const char* field;
  };
  const Case cases[] = {
      {"target_json/number-overflow.json", "omnimeter.target", "pitch_m"},
      {"rig_json/number-overflow.json", "omnimeter.rig", "main_camera.fx_px"},
      {"session_json/number-overflow.json", "omnimeter.session", "tracking.frame_rate_hz"},
      {"trajectory_json/number-overflow.json", "omnimeter.trajectory", "duration_s"},
      {"calibration_json/number-overflow.json", "omnimeter.calibration", "axes.axis1.direction[0]"},
      {"sequence_manifest/number-overflow.json", "omnimeter.sequence", "frames[1].pan_deg"},
  };
  for (const Case& c : cases) {
    const std::string path = source_dir() + "/tests/fuzz/regressions/" + c.file;
    INFO(path);
    const FormatError e = load_error(path, c.format);
    CHECK(e.file() == path);
    CHECK(e.field() == c.field);
    CHECK_THAT(e.what(), Catch::Contains("1e400") && Catch::Contains("out of range") &&
                             Catch::Contains("at byte"));
  }
}

TEST_CASE("integers beyond an int are refused, not wrapped", "[io][json]") {
  // 4294967297 = 2^32 + 1 would wrap to version 1 and be read as this build's version.
  const std::string path =
      scratch("version.json", R"({"format": "omnimeter.x", "version": 4294967297})");
  const FormatError e = load_error(path, "omnimeter.x");
  CHECK(e.field() == "version");
  CHECK_THAT(e.what(), Catch::Contains("out of range"));
  const JsonFile f("mem", nlohmann::json::parse(R"({"a": -2147483649, "b": -2147483648})"));
  CHECK_THROWS_AS(f.integer(f.root(), "a"), FormatError);
  CHECK(f.integer(f.root(), "b") == -2147483647 - 1);
  std::filesystem::remove(path);
}

TEST_CASE("invalid JSON gives the byte and the field being read", "[io][json]") {
  const std::string path = scratch("bad.json", R"({"format": "omnimeter.x", "list": [1, 2, x]})");
  const FormatError e = load_error(path, "omnimeter.x");
  CHECK(e.file() == path);
  CHECK(e.field() == "list[2]");
  CHECK_THAT(e.what(), Catch::Contains("byte 42"));
  std::filesystem::remove(path);
}

TEST_CASE("nesting is bounded and messages never dump a whole subtree", "[io][json]") {
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  const FormatError e = load_error(scratch("deep.json", deep), "omnimeter.x");
  CHECK_THAT(e.what(), Catch::Contains("nested deeper than 256"));
  CHECK(std::string(e.what()).size() < 2000);

  std::string big = R"({"format": "omnimeter.x", "version": [)";
  for (int i = 0; i < 10000; ++i) big += "12345,";
  big += "1]}";
  const FormatError v = load_error(scratch("big.json", big), "omnimeter.x");
  CHECK(v.field() == "version");
  CHECK_THAT(v.what(), Catch::Contains("an array of 10001"));
  CHECK(std::string(v.what()).size() < 300);
  CHECK(omni::io::brief(nlohmann::json(std::string(1000, 'a'))).size() < 50);
}
