# Tests of the faces: the session API, the C ABI (through a C host that dlopens the plugin) and the
# I++ DME server.
omni_add_test(session_test SOURCES session/session_test.cpp LINK omni::session TIMEOUT 60)
# Interim checks through the session: fake (flags, schedule, log) and the drifting simulated rig.
omni_add_test(check_session_test SOURCES session/check_session_test.cpp
              LINK omni::session omni::sim omni::check TIMEOUT 120)
# Instrument::halt from another thread during a move (fake, HaltableStage, simulated rig).
omni_add_test(halt_test SOURCES session/halt_test.cpp LINK omni::session omni::drivers_sim
              TIMEOUT 60)
# Real-time tracking through the session (rendered camera; SimStage and the PTU emulator on TCP).
omni_add_test(tracking_session_test
  SOURCES session/tracking_session_test.cpp
  LINK omni::session omni::emulators omni::drivers_sim omni::io
  TIMEOUT 120 LABELS slow)
# The live tracking run as a library call (what `omnimeter track --mode live` makes).
omni_add_test(live_track_run_test SOURCES session/live_track_run_test.cpp
              LINK omni::session omni::tracking omni::io TIMEOUT 120)

# A C99 host program (the plugin as a C host sees it): strict warnings, errors with OMNI_WERROR.
function(omni_add_c_host name source)
  add_executable(${name} ${source})
  set_target_properties(${name} PROPERTIES C_STANDARD 99 C_EXTENSIONS OFF)
  target_compile_options(${name} PRIVATE -Wall -Wextra -Wpedantic)
  if(OMNI_WERROR)
    target_compile_options(${name} PRIVATE -Werror)
  endif()
endfunction()

# The C host is compiled on its own and linked only with libdl: it sees the plugin as a host does.
omni_add_c_host(capi_host_test capi_host_test.c)
target_include_directories(capi_host_test PRIVATE ${PROJECT_SOURCE_DIR}/plugin/include)
target_link_libraries(capi_host_test PRIVATE ${CMAKE_DL_LIBS} m)
add_dependencies(capi_host_test omnimeter_plugin)
add_test(NAME capi_host_test
         COMMAND capi_host_test $<TARGET_FILE:omnimeter_plugin> ${CMAKE_CURRENT_SOURCE_DIR}/data
                 ${PROJECT_SOURCE_DIR}/share)
set_tests_properties(capi_host_test PROPERTIES TIMEOUT 60)
add_test(NAME capi_exports_test
         COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DLIB=$<TARGET_FILE:omnimeter_plugin>
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_exports.cmake)

# The intrinsics residual plot (SVG) on ViSP's grid36 photographs and a made-up result.
omni_add_test(report_intrinsics_plot_test SOURCES report/intrinsics_plot_test.cpp
              LINK omni::report omni::calibration omni::io TIMEOUT 120)

omni_add_test(ippdme_protocol_test SOURCES ippdme/protocol_test.cpp LINK omni::ippdme TIMEOUT 60)
omni_add_test(ippdme_engine_test SOURCES ippdme/engine_test.cpp LINK omni::ippdme TIMEOUT 60)
# NIST's conformance programs are not part of the repository: the one place to say where they are
# (docs/ippdme.md "Conformance"). Absent, the test reports SKIPPED with the reason.
set(OMNI_CONFORMANCE_DIR "${PROJECT_SOURCE_DIR}/../shared/conformance" CACHE PATH
    "Folder holding ippdme-nist/programs (NIST's I++ DME conformance programs)")
omni_add_test(ippdme_nist_replay_test SOURCES ippdme/nist_replay_test.cpp LINK omni::ippdme
              TIMEOUT 60)
set_property(TEST ippdme_nist_replay_test APPEND PROPERTY ENVIRONMENT
             "OMNI_CONFORMANCE_DIR=${OMNI_CONFORMANCE_DIR}")
set_tests_properties(ippdme_nist_replay_test PROPERTIES SKIP_RETURN_CODE 77)
omni_add_test(ippdme_server_test SOURCES ippdme/server_test.cpp LINK omni::ippdme TIMEOUT 60)

# docs/examples/host_example.c: the documented host, linked against the plugin as a host would.
omni_add_c_host(host_example ${PROJECT_SOURCE_DIR}/docs/examples/host_example.c)
target_link_libraries(host_example PRIVATE omnimeter_plugin)
add_test(NAME docs_host_example
         COMMAND host_example ${PROJECT_SOURCE_DIR}/share/sessions/fake-demo.json)
set_tests_properties(docs_host_example PROPERTIES TIMEOUT 30 PASS_REGULAR_EXPRESSION "at nominal")

# The truth calibration of a simulated rig (share/sessions/paper-2024-truth-calibration.json).
add_executable(make_truth_calibration make_truth_calibration.cpp)
target_link_libraries(make_truth_calibration PRIVATE omni::sim omni::calibration)
target_include_directories(make_truth_calibration PRIVATE ${PROJECT_SOURCE_DIR})
omni_target_options(make_truth_calibration)
# The study's scoring on hand-made cases.
omni_add_test(study_scoring_test SOURCES study/scoring_test.cpp LINK omni::study)

# The acceptance report through the command line: HTML and every SVG parsed (no browser).
add_test(NAME report_test
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/report/report_test.py $<TARGET_FILE:omnimeter>
                 ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(report_test PROPERTIES TIMEOUT 120
                     ENVIRONMENT "OMNI_SHARE_DIR=${PROJECT_SOURCE_DIR}/share")
# A C host printing every point of a session (the emulated rig's tests and benchmark).
omni_add_c_host(capi_rig_host capi_rig_host.c)
target_link_libraries(capi_rig_host PRIVATE omnimeter_plugin)

# Live tracking on a GenICam camera that vanishes (Aravis's GigE Vision simulator on loopback):
# SKIPPED (77) with the reason when the simulator cannot run.
add_executable(genicam_live_test genicam_live_test.cpp)
target_link_libraries(genicam_live_test PRIVATE Catch2::Catch2 omni::tracking omni::drivers_camera
  omni::drivers_sim)
target_include_directories(genicam_live_test PRIVATE ${PROJECT_SOURCE_DIR})
omni_target_options(genicam_live_test)
add_test(NAME genicam_live_test COMMAND genicam_live_test)
set_tests_properties(genicam_live_test PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77
  RESOURCE_LOCK gige_loopback)
