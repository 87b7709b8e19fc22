file(GLOB omni_kinematics_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
omni_add_library(kinematics
  SOURCES ${omni_kinematics_sources}
  PUBLIC_LINK omni::geometry)
