# omni_ippdme: the I++ DME server (spec 1.4.3): wire syntax, protocol engine, TCP server.
file(GLOB omni_ippdme_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
omni_add_library(ippdme
  SOURCES ${omni_ippdme_sources}
  PUBLIC_LINK omni::session Threads::Threads)
