# The tracking loop (issue 7): controller over core/servo, trajectories, the closed-loop
# simulations (point level, and on rendered images with core/sim + core/vision), reports.
# Target omni_tracking (the omnimeter CLI links it when it exists).
file(GLOB omni_tracking_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
omni_add_library(tracking
  SOURCES ${omni_tracking_sources}
  PUBLIC_LINK omni::servo omni::kinematics omni::io omni::sim omni::vision omni::measure
              omni::calibration omni::drivers_camera
              nlohmann_json::nlohmann_json)
