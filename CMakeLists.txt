cmake_minimum_required(VERSION 3.25)
project(holopyramid VERSION 0.1.0 LANGUAGES C CXX)

# Release by default: every number this project reports is measured on an optimised build.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(HOLO_BUILD_TESTS "Build the tests" ON)
option(HOLO_BUILD_BENCHMARKS "Build the benchmark programs" ON)
option(HOLO_BUILD_FUZZERS "Build libFuzzer targets (needs clang)" OFF)
set(HOLO_SANITIZE "" CACHE STRING "Sanitizer to build with: address, thread or empty")

list(APPEND CMAKE_MODULE_PATH ${CMAKE_SOURCE_DIR}/shared/cmake)
include(holo_dependencies)
include(holo_functions)
include(holo_fuzz)

enable_testing()

# Every folder below these that has a CMakeLists.txt is a unit; no hand-kept list can drift.
holo_add_units(shared)
add_subdirectory(msgs)
holo_add_units(nodes)
holo_add_units(tests)
