file(GLOB omni_drivers_transport_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
omni_add_library(drivers_transport
  SOURCES ${omni_drivers_transport_sources}
  PUBLIC_LINK omni::drivers_stage
  PRIVATE_LINK util)
