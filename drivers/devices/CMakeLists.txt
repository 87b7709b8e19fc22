# The device layer: PTU and Pelco-D stages over a transport, and open_stage(uri).
file(GLOB omni_drivers_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
omni_add_library(drivers
  SOURCES ${omni_drivers_sources}
  PUBLIC_LINK omni::drivers_stage omni::drivers_transport omni::drivers_protocol omni::drivers_sim)
