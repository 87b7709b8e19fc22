#include <catch2/catch.hpp>

#include "core/common/error.hpp"

TEST_CASE("FormatError names the file and the field") {
  const omni::FormatError e("rig.json", "camera.fx", "expected a positive number, got -3");
  CHECK(std::string(e.what()) == "rig.json: camera.fx: expected a positive number, got -3");
  CHECK(e.file() == "rig.json");
  CHECK(e.field() == "camera.fx");
}

TEST_CASE("every typed error is an omni::Error") {
  CHECK_THROWS_AS(throw omni::TimeoutError("t"), omni::Error);
  CHECK_THROWS_AS(throw omni::ProtocolError("p"), omni::Error);
  CHECK_THROWS_AS(throw omni::DeviceError("d"), omni::Error);
  CHECK_THROWS_AS(throw omni::CalibrationError("c"), omni::Error);
  CHECK_THROWS_AS(throw omni::NotVisibleError("n"), omni::Error);
  CHECK_THROWS_AS(throw omni::InvalidArgument("i"), omni::Error);
}
