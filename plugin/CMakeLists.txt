# The faces: the C ABI plugin, the I++ DME server, the session API they share, and the command
# line (added last, since it links whatever the others define).
file(GLOB _omni_plugin_parts LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(part ${_omni_plugin_parts})
  get_filename_component(_name ${part} NAME)
  if(IS_DIRECTORY ${part} AND EXISTS ${part}/CMakeLists.txt AND NOT _name STREQUAL "cli")
    add_subdirectory(${part})
  endif()
endforeach()
add_subdirectory(cli)
