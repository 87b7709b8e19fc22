# Camera sources: simulated (render callback), V4L2 (ViSP's grabber), recorded sequence.
file(GLOB omni_drivers_camera_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
omni_add_library(drivers_camera
  SOURCES ${omni_drivers_camera_sources}
  PUBLIC_LINK omni::drivers_stage visp_core
  PRIVATE_LINK visp_sensor)
