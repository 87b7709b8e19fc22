# The simulated stage: the one library of drivers/ that depends on core (kinematics).
file(GLOB omni_drivers_sim_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
omni_add_library(drivers_sim
  SOURCES ${omni_drivers_sim_sources}
  PUBLIC_LINK omni::drivers_stage omni::kinematics)
