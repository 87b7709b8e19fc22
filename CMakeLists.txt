cmake_minimum_required(VERSION 3.22)
project(omnimeter VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "One camera on a two-axis stage as a 3D point-measuring instrument")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_C_STANDARD 99)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(OMNI_WERROR "Treat warnings as errors (on in CI)" OFF)
option(OMNI_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(OMNI_BUILD_TESTS "Build the tests" ON)
option(OMNI_BUILD_BENCH "Build the benchmarks" ON)

if(OMNI_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/share/cmake")
include(OmniHelpers)
include(GNUInstallDirs)

# Every dependency comes from Debian's packages (share/install-deps.sh).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres 2.0 REQUIRED)
find_package(VISP 3.5 REQUIRED COMPONENTS visp_core visp_io visp_blob visp_vision visp_detection visp_robot visp_vs visp_sensor)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(Threads REQUIRED)

set(OMNI_SHARE_DIR "${CMAKE_CURRENT_SOURCE_DIR}/share")

add_subdirectory(core)
add_subdirectory(drivers)
add_subdirectory(plugin)

if(OMNI_BUILD_TESTS)
  find_package(Catch2 2 REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()

omni_install_package()
