# The `omnimeter` executable: main.cpp plus every cmd_*.cpp in this folder (each registers itself).
# It links every face library; plugin/CMakeLists.txt adds this folder last.
file(GLOB omni_cli_commands CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
add_executable(omnimeter main.cpp progress.cpp ${omni_cli_commands})
target_include_directories(omnimeter PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(omnimeter PRIVATE OMNI_VERSION_STRING="${PROJECT_VERSION}")
target_link_libraries(omnimeter PRIVATE omni::core omni::drivers omni::emulators omni::session
                      omni::ippdme omni::tracking omni::study omni::report CLI11::CLI11
                      nlohmann_json::nlohmann_json fmt::fmt Threads::Threads)
omni_target_options(omnimeter)
install(TARGETS omnimeter RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
