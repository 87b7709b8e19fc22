# End-to-end runs of the `omnimeter` command line on small rendered sequences.
add_test(NAME cli_end_to_end
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_end_to_end.sh $<TARGET_FILE:omnimeter>)
set_tests_properties(cli_end_to_end PROPERTIES TIMEOUT 600 LABELS "cli"
  ENVIRONMENT "OMNI_SHARE_DIR=${PROJECT_SOURCE_DIR}/share")
add_test(NAME cli_track_live
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/track_live.sh $<TARGET_FILE:omnimeter>)
set_tests_properties(cli_track_live PROPERTIES TIMEOUT 180 LABELS "cli;slow"
  ENVIRONMENT "OMNI_SHARE_DIR=${PROJECT_SOURCE_DIR}/share")
add_test(NAME cli_bad_input
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bad_input.sh $<TARGET_FILE:omnimeter>)
set_tests_properties(cli_bad_input PROPERTIES TIMEOUT 300 LABELS "cli"
  ENVIRONMENT "OMNI_SHARE_DIR=${PROJECT_SOURCE_DIR}/share")
add_test(NAME cli_track_checks
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/track_checks_test.py $<TARGET_FILE:omnimeter>
                 ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(cli_track_checks PROPERTIES TIMEOUT 120 LABELS "cli"
  ENVIRONMENT "OMNI_SHARE_DIR=${PROJECT_SOURCE_DIR}/share")
# The emulated rig over GigE Vision + PTU-TCP, each part its own process (SKIPPED, 77, with the
# reason when loopback cannot be had).
add_test(NAME cli_gige_rig
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/gige_rig.sh $<TARGET_FILE:omnimeter>
                 $<TARGET_FILE:capi_rig_host>)
set_tests_properties(cli_gige_rig PROPERTIES TIMEOUT 240 LABELS "cli" SKIP_RETURN_CODE 77
  RESOURCE_LOCK gige_loopback ENVIRONMENT "OMNI_SHARE_DIR=${PROJECT_SOURCE_DIR}/share")
# calibrate intrinsics on a folder of photographs (ViSP's grid36), frames accounted for; --plot and
# the progress lines in a log (stderr not a terminal).
add_test(NAME cli_intrinsics
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/intrinsics_cli.sh $<TARGET_FILE:omnimeter>)
set_tests_properties(cli_intrinsics PROPERTIES TIMEOUT 120 LABELS "cli")
# make demo's job: the seed's rail test, every method either in the table or named with why it
# was refused (a refused method once left "incomplete result" with exit code 0), the table's
# first row there and the joint bundle's mean last (a method whose points were all refused once
# left a table without rows).
add_test(NAME cli_demo COMMAND $<TARGET_FILE:omnimeter> demo)
set_tests_properties(cli_demo PROPERTIES TIMEOUT 300 LABELS "cli"
  ENVIRONMENT "OMNI_SHARE_DIR=${PROJECT_SOURCE_DIR}/share"
  PASS_REGULAR_EXPRESSION "\n  1 +[0-9.]+ +[0-9.]+ +[-+][0-9.]+[^\n]*\n(.|\n)*mean \\|error\\|: seed's [0-9.]+ mm, [^\n]*ours C [0-9.]+ mm \\(the seed"
  FAIL_REGULAR_EXPRESSION "incomplete result;no method gave a result;no seed gave a result")
# Board files: the dot target as a board for calibrate intrinsics (within 3 sigma of the true
# camera), calibrate axes --board (the same calibration as the sequence's board; a circle grid
# refused, exit 2).
add_test(NAME cli_board
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/board_cli.sh $<TARGET_FILE:omnimeter>)
set_tests_properties(cli_board PROPERTIES TIMEOUT 300 LABELS "cli"
  ENVIRONMENT "OMNI_SHARE_DIR=${PROJECT_SOURCE_DIR}/share")
