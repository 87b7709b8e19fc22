# Installs this build tree into a temporary prefix (`cmake --install` of the current build) and
# configures, builds and runs a tiny consumer project against it with find_package(omnimeter)
# and omni::core. Label "install"; run alone with `ctest -L install`.
add_test(NAME install_consumer
  COMMAND ${CMAKE_COMMAND}
    -DOMNI_BUILD_DIR=${PROJECT_BINARY_DIR}
    -DOMNI_CONSUMER_SOURCE=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DOMNI_WORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_consumer
    -DOMNI_GENERATOR=${CMAKE_GENERATOR}
    -DOMNI_CXX_COMPILER=${CMAKE_CXX_COMPILER}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/run_install_test.cmake)
set_tests_properties(install_consumer PROPERTIES LABELS install TIMEOUT 300 RUN_SERIAL TRUE)
