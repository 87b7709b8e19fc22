# The library: one CMake library per folder. Arrows point one way:
# vision/sim/calibration/measure -> geometry/kinematics -> common; never back.
set(OMNI_CORE_PARTS common io geometry kinematics vision sim calibration measure servo)
foreach(part ${OMNI_CORE_PARTS})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()

# omni::core: everything above, for consumers that want the whole library.
add_library(omni_core INTERFACE)
foreach(part ${OMNI_CORE_PARTS})
  if(TARGET omni_${part})
    target_link_libraries(omni_core INTERFACE omni_${part})
  endif()
endforeach()
set_target_properties(omni_core PROPERTIES EXPORT_NAME core)
add_library(omni::core ALIAS omni_core)
install(TARGETS omni_core EXPORT omnimeterTargets)
