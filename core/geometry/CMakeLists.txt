file(GLOB omni_geometry_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
omni_add_library(geometry
  SOURCES ${omni_geometry_sources}
  PUBLIC_LINK omni::common Eigen3::Eigen
  PRIVATE_LINK Ceres::ceres)
