omni_add_bench(calibration SOURCES calibration_bench.cpp
  LINK omni_calib_testkit omni::measure omni::sim omni::io nlohmann_json::nlohmann_json)
