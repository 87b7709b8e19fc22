# One fuzz harness per parser (docs/building.md "Fuzzing"). In the fuzz preset (clang, OMNI_FUZZ)
# each is a libFuzzer binary; `make fuzz` runs them (run_fuzzers.sh reads targets.txt, written
# here). In every other preset each is linked with replay_main.cpp and ctest replays its seeds,
# its hand-made corpus (corpus/NAME) and the inputs that once failed (regressions/NAME).
#
#   omni_add_fuzzer(NAME SOURCES a.cpp LINK omni::lib [PARSER_SOURCES p.cpp PARSER_LINK omni::small]
#                   SEEDS file-or-folder...)
#     -> executable fuzz_NAME; dictionary dict/NAME.dict when present.
# PARSER_SOURCES / PARSER_LINK: in the instrumented presets (fuzz, asan) the harness compiles the
# parser's own source files and links only what they need, instead of a library that pulls in
# most of the tree (session, tracking, calibration, ippdme), so that CI builds little with the
# sanitizers. A parser that gains a dependency shows as a link error there (`make fuzz`, CI).
set(OMNI_FUZZ_TARGETS_FILE ${CMAKE_CURRENT_BINARY_DIR}/targets.txt)
file(WRITE ${OMNI_FUZZ_TARGETS_FILE} "")
add_library(omni_fuzz_support STATIC fuzz_support.cpp)
target_include_directories(omni_fuzz_support PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_features(omni_fuzz_support PUBLIC cxx_std_17)
omni_target_options(omni_fuzz_support)
if(NOT TARGET fuzzers)
  add_custom_target(fuzzers)
endif()

function(omni_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LINK;PARSER_SOURCES;PARSER_LINK;SEEDS" ${ARGN})
  set(target fuzz_${name})
  if((OMNI_FUZZ OR OMNI_SANITIZE) AND ARG_PARSER_SOURCES)
    list(TRANSFORM ARG_PARSER_SOURCES PREPEND ${PROJECT_SOURCE_DIR}/)
    add_executable(${target} ${ARG_SOURCES} ${ARG_PARSER_SOURCES})
    target_link_libraries(${target} PRIVATE omni_fuzz_support ${ARG_PARSER_LINK})
  else()
    add_executable(${target} ${ARG_SOURCES})
    target_link_libraries(${target} PRIVATE omni_fuzz_support ${ARG_LINK})
  endif()
  omni_target_options(${target})
  add_dependencies(fuzzers ${target})
  set(inputs ${ARG_SEEDS})
  foreach(dir corpus/${name} regressions/${name})
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir})
      list(APPEND inputs ${CMAKE_CURRENT_SOURCE_DIR}/${dir})
    endif()
  endforeach()
  set(dict -)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/dict/${name}.dict)
    set(dict ${CMAKE_CURRENT_SOURCE_DIR}/dict/${name}.dict)
  endif()
  list(JOIN inputs " " inputs_line)
  file(APPEND ${OMNI_FUZZ_TARGETS_FILE}
       "${name}\t${CMAKE_CURRENT_BINARY_DIR}/${target}\t${dict}\t${inputs_line}\n")
  if(OMNI_FUZZ)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  else()
    target_sources(${target} PRIVATE replay_main.cpp)
    add_test(NAME fuzz_replay_${name} COMMAND ${target} ${inputs})
    set_tests_properties(fuzz_replay_${name} PROPERTIES TIMEOUT 120 LABELS fuzz)
  endif()
endfunction()

set(share ${PROJECT_SOURCE_DIR}/share)
omni_add_fuzzer(ippdme_line SOURCES ippdme_line_fuzz.cpp LINK omni::ippdme
  PARSER_SOURCES plugin/ippdme/protocol.cpp PARSER_LINK omni::common)
omni_add_fuzzer(ptu_reply SOURCES ptu_reply_fuzz.cpp LINK omni::drivers_protocol)
omni_add_fuzzer(pelco_frame SOURCES pelco_frame_fuzz.cpp LINK omni::drivers_protocol)
omni_add_fuzzer(target_json SOURCES target_json_fuzz.cpp LINK omni::vision
  SEEDS ${share}/targets)
omni_add_fuzzer(board_json SOURCES board_json_fuzz.cpp LINK omni::vision SEEDS ${share}/boards)
omni_add_fuzzer(calibration_json SOURCES calibration_json_fuzz.cpp LINK omni::calibration
  PARSER_SOURCES core/calibration/calibration_file.cpp core/calibration/calibration.cpp
                 core/calibration/calibration_quality.cpp
  PARSER_LINK omni::kinematics omni::io
  SEEDS ${share}/sessions/paper-2024-calibration.json ${share}/sessions/fake/calibration.json)
omni_add_fuzzer(rig_json SOURCES rig_json_fuzz.cpp LINK omni::sim SEEDS ${share}/rigs/paper-2024.json)
omni_add_fuzzer(session_json SOURCES session_json_fuzz.cpp LINK omni::session
  PARSER_SOURCES plugin/session/session_config.cpp plugin/session/check_config.cpp
  PARSER_LINK omni::io
  SEEDS ${share}/sessions/sim-paper-2024.json ${share}/sessions/fake-demo.json
        ${PROJECT_SOURCE_DIR}/tests/plugin/data)
omni_add_fuzzer(trajectory_json SOURCES trajectory_json_fuzz.cpp LINK omni::tracking
  PARSER_SOURCES plugin/tracking/trajectory.cpp PARSER_LINK omni::io
  SEEDS ${share}/trajectories/jump.json ${share}/trajectories/t2-rail-100mms.json
        ${share}/trajectories/walk-360.json)
omni_add_fuzzer(sequence_manifest SOURCES sequence_manifest_fuzz.cpp LINK omni::io)
omni_add_fuzzer(image SOURCES image_fuzz.cpp LINK omni::vision)
omni_add_fuzzer(camera_xml SOURCES camera_xml_fuzz.cpp LINK omni::vision SEEDS ${share}/cameras)
omni_add_fuzzer(points_csv SOURCES points_csv_fuzz.cpp LINK omni::measure
  PARSER_SOURCES core/measure/points_csv.cpp core/measure/measured_point.cpp PARSER_LINK omni::io
  SEEDS ${PROJECT_SOURCE_DIR}/tests/cli/data/resume-bad-rows.csv)
