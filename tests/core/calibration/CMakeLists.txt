# Point-level synthetic rig and rendered-board helpers shared by the calibration/measurement tests
# and the benchmarks.
add_library(omni_calib_testkit STATIC testkit/synthetic_rig.cpp testkit/rendered_boards.cpp)
target_include_directories(omni_calib_testkit PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(omni_calib_testkit PUBLIC omni::calibration)
omni_target_options(omni_calib_testkit)

omni_add_test(calibration_paper_test SOURCES paper_method_test.cpp LINK omni_calib_testkit)
omni_add_test(calibration_bundle_test SOURCES bundle_test.cpp LINK omni_calib_testkit)
omni_add_test(calibration_set_cost_test SOURCES set_cost_test.cpp LINK omni_calib_testkit)
omni_add_test(calibration_file_test SOURCES calibration_file_test.cpp LINK omni_calib_testkit)
omni_add_test(calibration_intrinsics_test SOURCES intrinsics_test.cpp LINK omni_calib_testkit)
omni_add_test(calibration_sequence_test SOURCES sequence_calibration_test.cpp
  LINK omni_calib_testkit omni::sim)
omni_add_test(calibration_metrics_test SOURCES calibration_metrics_test.cpp LINK omni::calibration)
omni_add_test(calibration_valid_range_test SOURCES valid_range_test.cpp
  LINK omni_calib_testkit omni::measure)
omni_add_test(calibration_target_association_test SOURCES target_association_test.cpp
  LINK omni::calibration omni::sim TIMEOUT 120)
omni_add_test(calibration_sequence_board_test SOURCES sequence_board_test.cpp
  LINK omni::calibration omni::sim)
omni_add_test(calibration_quality_test SOURCES quality_test.cpp LINK omni_calib_testkit)
omni_add_test(calibration_intrinsics_frames_test SOURCES intrinsics_frames_test.cpp
  LINK omni::calibration opencv_imgproc)
omni_add_test(calibration_grid36_test SOURCES grid36_test.cpp
  LINK omni::calibration opencv_imgproc opencv_calib3d)
omni_add_test(calibration_circle_bias_test SOURCES circle_bias_calibration_test.cpp
  LINK omni_calib_testkit omni::sim)
omni_add_test(calibration_intrinsics_coverage_test SOURCES intrinsics_coverage_test.cpp
  LINK omni_calib_testkit omni::sim LABELS slow)
omni_add_test(calibration_dot_target_intrinsics_test SOURCES dot_target_intrinsics_test.cpp
  LINK omni::calibration omni::sim)
omni_add_test(calibration_circle_grid_blur_test SOURCES circle_grid_blur_test.cpp
  LINK omni_calib_testkit omni::sim)
