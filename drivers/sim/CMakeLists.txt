# The simulated stage: the one library of drivers/ that depends on core (kinematics). When core/sim
# provides the rig reader, rig_stage_options.cpp is built too and links it, so that `sim:?rig=FILE`
# and `omnimeter emulate --rig FILE` simulate a rig file's stage (OMNI_DRIVERS_HAVE_RIG).
set(omni_drivers_sim_sources stage_clock.cpp axis_motion.cpp sim_stage.cpp)
set(omni_drivers_sim_links omni::drivers_stage omni::kinematics)
if(TARGET omni_sim AND EXISTS ${PROJECT_SOURCE_DIR}/core/sim/rig.hpp)
  list(APPEND omni_drivers_sim_sources rig_stage_options.cpp)
  list(APPEND omni_drivers_sim_links omni::sim)
  set(omni_drivers_have_rig ON)
endif()
omni_add_library(drivers_sim
  SOURCES ${omni_drivers_sim_sources}
  PUBLIC_LINK ${omni_drivers_sim_links})
if(omni_drivers_have_rig)
  target_compile_definitions(omni_drivers_sim PUBLIC OMNI_DRIVERS_HAVE_RIG=1)
endif()
