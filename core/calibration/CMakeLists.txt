# Calibration: camera projection (ViSP's model, templated for Ceres), the seed's axis calibration
# ("paper"), bundle calibration (Ceres), intrinsics (Zhang), the calibration file.
# docs/calibration.md. Estimators take plain observation structs (pixels + readings), no images;
# only sequence_calibration/checkerboard_detect read images (omni::vision for the dot target).
file(GLOB omni_calibration_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
omni_add_library(calibration
  SOURCES ${omni_calibration_sources}
  PUBLIC_LINK omni::kinematics omni::io omni::vision Ceres::ceres
  PRIVATE_LINK ${VISP_LIBRARIES} opencv_core opencv_imgproc opencv_calib3d)
target_compile_definitions(omni_calibration PRIVATE OMNI_SOFTWARE_VERSION="${PROJECT_VERSION}")
