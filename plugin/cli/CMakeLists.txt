# The `omnimeter` executable: main.cpp plus every cmd_*.cpp in this folder (each registers itself).
# It links whatever libraries exist; plugin/CMakeLists.txt adds this folder last.
file(GLOB omni_cli_commands CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
add_executable(omnimeter main.cpp ${omni_cli_commands})
target_include_directories(omnimeter PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(omnimeter PRIVATE OMNI_VERSION_STRING="${PROJECT_VERSION}"
                                             OMNI_SHARE_DIR_BUILD="${PROJECT_SOURCE_DIR}/share")
set(omni_cli_links omni::core CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt Threads::Threads)
foreach(lib omni_drivers omni_emulators omni_session omni_ippdme omni_tracking omni_study)
  list(APPEND omni_cli_links $<TARGET_NAME_IF_EXISTS:${lib}>)
endforeach()
target_link_libraries(omnimeter PRIVATE ${omni_cli_links})
omni_target_options(omnimeter)
install(TARGETS omnimeter RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
