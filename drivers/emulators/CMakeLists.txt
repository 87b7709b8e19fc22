file(GLOB omni_emulators_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
omni_add_library(emulators
  SOURCES ${omni_emulators_sources}
  PUBLIC_LINK omni::drivers_sim omni::drivers_protocol omni::drivers_transport Threads::Threads)
