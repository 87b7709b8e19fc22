# A project outside omnimeter that uses its installed package: find_package + omni::core.
cmake_minimum_required(VERSION 3.22)
project(omni_consumer LANGUAGES C CXX)
find_package(omnimeter REQUIRED)
add_executable(omni_consumer main.cpp)
target_link_libraries(omni_consumer PRIVATE omni::core)
