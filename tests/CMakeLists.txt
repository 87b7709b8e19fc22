# Tests mirror the source tree; each folder adds its own test executables with omni_add_test.
set(OMNI_TEST_DIRS
  core/common core/geometry core/kinematics core/io core/vision core/sim core/calibration core/measure
  drivers plugin tracking cli install bench)
foreach(dir ${OMNI_TEST_DIRS})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
