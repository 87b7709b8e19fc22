omni_add_test(calibration_projection_test SOURCES projection_test.cpp
  LINK omni::calibration ${VISP_LIBRARIES})
