# The project's CMake vocabulary: one call per unit.
#
#   holo_add_library(NAME SOURCES a.cpp ... [DEPS target ...])
#       -> static library target holo_NAME (alias holo::NAME); includes are rooted at the
#          repository top, so code says #include "shared/ring/ring.hpp".
#   holo_add_executable(NAME SOURCES main.cpp ... [DEPS ...])
#       -> executable build/bin/NAME (CLI tools are named holo-<verb>, nodes holo_<node>).
#   holo_add_node(NAME SOURCES ... [DEPS ...])
#       -> executable build/bin/holo_NAME, the binary a launch file names as `executable: NAME`.
#   holo_add_gtest(NAME SOURCES ... [DEPS ...] LABEL unit|integration|golden [TIMEOUT s])
#       -> one gtest executable, discovered into CTest, every case carrying that one label.
#   holo_add_benchmark(NAME SOURCES ... [DEPS ...])
#       -> build/bin/bench_NAME (Google Benchmark or a small tool; never run by the tests).
#   holo_add_units(DIR) -> add_subdirectory for every child of DIR holding a CMakeLists.txt
#       (only those named in HOLO_UNITS when that is set).

add_library(holo_warnings INTERFACE)
target_compile_options(holo_warnings INTERFACE -Wall -Wextra -Wno-unused-parameter
                       -Wno-missing-field-initializers)
add_library(holo_root INTERFACE)
target_include_directories(holo_root INTERFACE ${CMAKE_SOURCE_DIR})
target_compile_definitions(holo_root INTERFACE HOLO_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                           HOLO_BINARY_DIR="${CMAKE_BINARY_DIR}")
if(HOLO_SANITIZE)
  target_compile_options(holo_root INTERFACE -fsanitize=${HOLO_SANITIZE} -fno-omit-frame-pointer)
  target_link_options(holo_root INTERFACE -fsanitize=${HOLO_SANITIZE})
endif()

function(_holo_common target)
  cmake_parse_arguments(A "" "" "DEPS" ${ARGN})
  target_link_libraries(${target} PUBLIC holo_root PRIVATE holo_warnings)
  if(A_DEPS)
    target_link_libraries(${target} PUBLIC ${A_DEPS})
  endif()
endfunction()

function(holo_add_library name)
  cmake_parse_arguments(A "" "" "SOURCES;DEPS" ${ARGN})
  if(A_SOURCES)
    add_library(holo_${name} STATIC ${A_SOURCES})
    _holo_common(holo_${name} DEPS ${A_DEPS})
  else()
    add_library(holo_${name} INTERFACE)
    target_link_libraries(holo_${name} INTERFACE holo_root ${A_DEPS})
  endif()
  add_library(holo::${name} ALIAS holo_${name})
endfunction()

function(holo_add_executable name)
  cmake_parse_arguments(A "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${A_SOURCES})
  _holo_common(${name} DEPS ${A_DEPS})
endfunction()

function(holo_add_node name)
  cmake_parse_arguments(A "" "" "SOURCES;DEPS" ${ARGN})
  holo_add_executable(holo_${name} SOURCES ${A_SOURCES} DEPS ${A_DEPS})
endfunction()

include(GoogleTest)
# The main of every gtest executable (shared/testing/gtest_main.cpp): a test whose suite set-up
# failed ends as a failure, never as the "[  SKIPPED ]" line that CTest's pattern for discovered
# tests reads as a skip.
if(HOLO_BUILD_TESTS AND NOT TARGET holo_gtest_main)
  add_library(holo_gtest_main STATIC ${CMAKE_CURRENT_LIST_DIR}/../testing/gtest_main.cpp)
  target_link_libraries(holo_gtest_main PUBLIC GTest::gtest)
endif()

# SERIAL: the test runs alone under `ctest -j` (RUN_SERIAL), for a test that measures the machine's
# time (tests/governor: a CPU hog against a budget calibrated in the run).
function(holo_add_gtest name)
  cmake_parse_arguments(A "SERIAL" "LABEL;TIMEOUT" "SOURCES;DEPS" ${ARGN})
  if(NOT HOLO_BUILD_TESTS)
    return()
  endif()
  if(NOT A_LABEL MATCHES "^(unit|integration|golden)$")
    message(FATAL_ERROR "holo_add_gtest(${name}): LABEL must be unit, integration or golden, got '${A_LABEL}'")
  endif()
  if(NOT A_TIMEOUT)
    set(A_TIMEOUT 120)
  endif()
  add_executable(test_${name} ${A_SOURCES})
  _holo_common(test_${name} DEPS ${A_DEPS} GTest::gtest holo_gtest_main GTest::gmock)
  set_target_properties(test_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  set(serial)
  if(A_SERIAL)
    set(serial RUN_SERIAL TRUE)
  endif()
  gtest_discover_tests(test_${name} PROPERTIES LABELS ${A_LABEL} TIMEOUT ${A_TIMEOUT} ${serial}
                       DISCOVERY_TIMEOUT 60 WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
endfunction()

# An integration gtest of a node process checked by an independent Python program from the
# project's venv (scripts/setup.sh installs its packages): the interpreter's path is compiled in as
# PYTHON_DEFINE, HOLO_PYTHON overrides it, and a missing interpreter or package fails the test (an
# independent check that silently skips is no check). The test depends on the node's binary.
function(holo_add_python_checked_gtest name)
  cmake_parse_arguments(A "" "NODE;PYTHON_DEFINE;TIMEOUT" "SOURCES;DEPS" ${ARGN})
  if(NOT HOLO_BUILD_TESTS)
    return()
  endif()
  set(python "${HOLO_PYTHON}")
  if(NOT python)
    set(python "${CMAKE_SOURCE_DIR}/.venv/bin/python")
  endif()
  holo_add_gtest(${name} SOURCES ${A_SOURCES} DEPS ${A_DEPS} LABEL integration TIMEOUT ${A_TIMEOUT})
  target_compile_definitions(test_${name} PRIVATE ${A_PYTHON_DEFINE}="${python}")
  add_dependencies(test_${name} ${A_NODE})
endfunction()

function(holo_add_benchmark name)
  cmake_parse_arguments(A "" "" "SOURCES;DEPS" ${ARGN})
  if(NOT HOLO_BUILD_BENCHMARKS)
    return()
  endif()
  holo_add_executable(bench_${name} SOURCES ${A_SOURCES} DEPS ${A_DEPS})
endfunction()

function(holo_add_units dir)
  file(GLOB children LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/${dir}/*)
  list(SORT children)
  foreach(child ${children})
    if(IS_DIRECTORY ${child} AND EXISTS ${child}/CMakeLists.txt)
      file(RELATIVE_PATH rel ${CMAKE_SOURCE_DIR} ${child})
      # HOLO_UNITS (a ;-list of unit paths such as shared/ring;nodes/compositor) builds a subset:
      # for working on one part while another part of the tree is mid-change.
      if(HOLO_UNITS AND NOT rel IN_LIST HOLO_UNITS)
        continue()
      endif()
      add_subdirectory(${child})
    endif()
  endforeach()
endfunction()
