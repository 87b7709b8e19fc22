file(GLOB omni_drivers_protocol_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
omni_add_library(drivers_protocol
  SOURCES ${omni_drivers_protocol_sources}
  PUBLIC_LINK omni::common)
