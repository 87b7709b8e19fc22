omni_add_library(geometry
  SOURCES axis_line.cpp
  PUBLIC_LINK omni::common Eigen3::Eigen)
