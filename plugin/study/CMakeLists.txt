# The accuracy study and the demo (issue 4): render with core/sim, calibrate with core/calibration,
# measure with core/measure, score against the simulation's truth.
file(GLOB omni_study_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
omni_add_library(study
  SOURCES ${omni_study_sources}
  PUBLIC_LINK omni::core nlohmann_json::nlohmann_json
  PRIVATE_LINK fmt::fmt)
