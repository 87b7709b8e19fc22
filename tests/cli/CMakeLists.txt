# End-to-end runs of the `omnimeter` command line on small rendered sequences.
add_test(NAME cli_end_to_end
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_end_to_end.sh $<TARGET_FILE:omnimeter>)
set_tests_properties(cli_end_to_end PROPERTIES TIMEOUT 600 LABELS "cli"
  ENVIRONMENT "OMNI_SHARE_DIR=${PROJECT_SOURCE_DIR}/share")
add_test(NAME cli_track_live
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/track_live.sh $<TARGET_FILE:omnimeter>)
set_tests_properties(cli_track_live PROPERTIES TIMEOUT 180 LABELS "cli;slow"
  ENVIRONMENT "OMNI_SHARE_DIR=${PROJECT_SOURCE_DIR}/share")
