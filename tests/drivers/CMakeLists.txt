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
omni_add_test(drivers_cli_test
  SOURCES emulate_cli_test.cpp
  LINK omni::drivers)
target_compile_definitions(drivers_cli_test PRIVATE OMNI_CLI_PATH="$<TARGET_FILE:omnimeter>")
add_dependencies(drivers_cli_test omnimeter)
omni_add_test(drivers_camera_test
  SOURCES camera_source_test.cpp
  LINK omni::drivers_camera omni::drivers_sim omni::io visp_io)
# The GenICam camera's pure parts: pixel formats, the camera clock map, URIs, exposure readings.
omni_add_test(drivers_genicam_test
  SOURCES camera/mono_pixels_test.cpp camera/device_clock_test.cpp camera/genicam_settings_test.cpp
  LINK omni::drivers_camera)
# The GenICam source against Aravis's GigE Vision simulator on loopback: SKIPPED (77) with the
# reason when the simulator cannot run; every GigE test takes the loopback lock (fake_gv_camera.hpp).
add_executable(drivers_genicam_fake_test camera/genicam_fake_test.cpp)
target_link_libraries(drivers_genicam_fake_test PRIVATE Catch2::Catch2 omni::drivers_camera)
target_include_directories(drivers_genicam_fake_test PRIVATE ${PROJECT_SOURCE_DIR})
omni_target_options(drivers_genicam_fake_test)
add_test(NAME drivers_genicam_fake_test COMMAND drivers_genicam_fake_test --order rand --rng-seed 12345)
set_tests_properties(drivers_genicam_fake_test PROPERTIES TIMEOUT 180 SKIP_RETURN_CODE 77
  RESOURCE_LOCK gige_loopback)
# The emulated rig's renderer alone (no network): regions and the reused render.
omni_add_test(drivers_rig_renderer_test
  SOURCES camera/rig_camera_renderer_test.cpp
  LINK omni::emulators omni::sim)
# The emulated rig (PTU on TCP + GigE Vision camera) in process, through the GenICam source.
add_executable(drivers_rig_emulator_test camera/rig_emulator_test.cpp)
target_link_libraries(drivers_rig_emulator_test PRIVATE Catch2::Catch2 omni::drivers_camera
  omni::emulators omni::sim omni::vision)
target_include_directories(drivers_rig_emulator_test PRIVATE ${PROJECT_SOURCE_DIR})
omni_target_options(drivers_rig_emulator_test)
add_test(NAME drivers_rig_emulator_test COMMAND drivers_rig_emulator_test --order rand --rng-seed 12345)
set_tests_properties(drivers_rig_emulator_test PROPERTIES TIMEOUT 180 SKIP_RETURN_CODE 77
  RESOURCE_LOCK gige_loopback
  ENVIRONMENT "OMNI_SHARE_DIR=${PROJECT_SOURCE_DIR}/share")
