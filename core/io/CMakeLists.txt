# Shared file plumbing: atomic writes and JSON with errors naming file and field. Each format's
# own reader/writer lives next to its type (target in vision/, rig in sim/, ...), or here when it
# belongs to no other part (the recorded sequence, results).
file(GLOB omni_io_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
omni_add_library(io
  SOURCES ${omni_io_sources}
  PUBLIC_LINK omni::common Eigen3::Eigen nlohmann_json::nlohmann_json)
