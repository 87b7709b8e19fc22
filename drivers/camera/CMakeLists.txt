# Camera sources: simulated (render callback), V4L2 (ViSP's grabber), and, when core/io provides
# the recorded-sequence format, recorded sequences.
set(omni_drivers_camera_sources sim_camera_source.cpp v4l2_camera_source.cpp)
set(omni_drivers_camera_private visp_sensor)
if(TARGET omni_io AND EXISTS ${PROJECT_SOURCE_DIR}/core/io/sequence.hpp)
  list(APPEND omni_drivers_camera_sources recorded_camera_source.cpp)
  list(APPEND omni_drivers_camera_private omni::io visp_io)
  set(omni_drivers_have_recorded ON)
endif()
omni_add_library(drivers_camera
  SOURCES ${omni_drivers_camera_sources}
  PUBLIC_LINK omni::drivers_stage visp_core
  PRIVATE_LINK ${omni_drivers_camera_private})
if(omni_drivers_have_recorded)
  target_compile_definitions(omni_drivers_camera PUBLIC OMNI_DRIVERS_HAVE_RECORDED=1)
endif()
