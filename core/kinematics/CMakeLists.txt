omni_add_library(kinematics
  SOURCES encoder_model.cpp
  PUBLIC_LINK omni::geometry)
