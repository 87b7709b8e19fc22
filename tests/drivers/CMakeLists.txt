# Tests of drivers/ (docs/drivers.md): protocols byte for byte, the simulated stage on a manual
# clock, transports, emulators, and each driver against its emulator over a pty and over TCP.
omni_add_test(drivers_protocol_test
  SOURCES ptu_protocol_test.cpp pelco_protocol_test.cpp
  LINK omni::drivers_protocol)
omni_add_test(drivers_sim_test
  SOURCES sim_stage_test.cpp
  LINK omni::drivers_sim)
omni_add_test(drivers_emulator_test
  SOURCES ptu_emulator_test.cpp pelco_emulator_test.cpp
  LINK omni::emulators)
omni_add_test(drivers_transport_test
  SOURCES transport_test.cpp
  LINK omni::drivers_transport)
omni_add_test(drivers_device_test
  SOURCES ptu_stage_test.cpp ptu_stage_fake_test.cpp pelco_stage_test.cpp stage_uri_test.cpp
  LINK omni::drivers omni::emulators)
if(TARGET omnimeter)
  omni_add_test(drivers_cli_test
    SOURCES emulate_cli_test.cpp
    LINK omni::drivers)
  target_compile_definitions(drivers_cli_test PRIVATE OMNI_CLI_PATH="$<TARGET_FILE:omnimeter>")
  add_dependencies(drivers_cli_test omnimeter)
endif()
omni_add_test(drivers_camera_test
  SOURCES camera_source_test.cpp
  LINK omni::drivers_camera omni::drivers_sim)
if(TARGET omni_io)
  target_link_libraries(drivers_camera_test PRIVATE omni::io visp_io)
endif()
