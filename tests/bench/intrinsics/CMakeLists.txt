omni_add_bench(intrinsics SOURCES intrinsics_bench.cpp cramer_rao.cpp
  LINK omni_calib_testkit omni::calibration omni::sim opencv_imgproc opencv_calib3d nlohmann_json::nlohmann_json)
