# libFuzzer targets. libFuzzer needs clang while the main build uses GCC, so each fuzz target is a
# small CMake project of its own (shared/<unit>/fuzz/CMakeLists.txt) that includes this file:
#   holo_fuzz_project()                      clang check, C++20, HOLO_ROOT
#   holo_fuzz_executable(EXE SOURCES...)     the target with the sanitizers and the repo includes
#   holo_fuzz_test(TEST EXE SEEDS a,b MAX_LEN N)   a bounded run (HOLO_FUZZ_SECONDS) as a CTest test
# and the main build (with -DHOLO_BUILD_FUZZERS=ON) builds that project with clang++ and registers
# the same test:
#   holo_add_fuzzer(NAME unit_fuzzer DIR fuzz EXECUTABLE EXE TEST TEST SEEDS a,b MAX_LEN N)
set(HOLO_FUZZ_RUN_SCRIPT ${CMAKE_CURRENT_LIST_DIR}/run_fuzzer.cmake)
get_filename_component(HOLO_FUZZ_ROOT ${CMAKE_CURRENT_LIST_DIR}/../.. ABSOLUTE)

macro(holo_fuzz_project)
  set(CMAKE_CXX_STANDARD 20)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "libFuzzer needs clang: configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  set(HOLO_ROOT ${HOLO_FUZZ_ROOT})
  set(HOLO_FUZZ_SECONDS 20 CACHE STRING "how long the CTest fuzz run lasts")
  enable_testing()
endmacro()

function(holo_fuzz_executable exe)
  cmake_parse_arguments(F "" "" "SOURCES" ${ARGN})
  add_executable(${exe} ${F_SOURCES})
  target_include_directories(${exe} PRIVATE ${HOLO_FUZZ_ROOT})
  set(san -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
  target_compile_options(${exe} PRIVATE ${san} -g -O1 -fno-omit-frame-pointer)
  target_link_options(${exe} PRIVATE ${san})
endfunction()

function(_holo_fuzz_add_test test fuzzer seeds work max_len seconds)
  add_test(NAME ${test}
           COMMAND ${CMAKE_COMMAND} -DFUZZER=${fuzzer} "-DSEEDS=${seeds}" -DWORK=${work}
                   -DSECONDS=${seconds} -DMAX_LEN=${max_len} -P ${HOLO_FUZZ_RUN_SCRIPT})
  set_tests_properties(${test} PROPERTIES LABELS unit TIMEOUT 60)
endfunction()

function(holo_fuzz_test test exe)
  cmake_parse_arguments(F "" "SEEDS;MAX_LEN" "" ${ARGN})
  _holo_fuzz_add_test(${test} $<TARGET_FILE:${exe}> "${F_SEEDS}" ${CMAKE_CURRENT_BINARY_DIR}/work ${F_MAX_LEN}
                      ${HOLO_FUZZ_SECONDS})
endfunction()

function(holo_add_fuzzer)
  cmake_parse_arguments(F "" "NAME;DIR;EXECUTABLE;TEST;SEEDS;MAX_LEN" "" ${ARGN})
  if(NOT (HOLO_BUILD_FUZZERS AND HOLO_BUILD_TESTS))
    return()
  endif()
  find_program(HOLO_CLANGXX NAMES clang++ clang++-14)
  if(NOT HOLO_CLANGXX)
    message(FATAL_ERROR "HOLO_BUILD_FUZZERS needs clang++ (apt-get install clang)")
  endif()
  include(ExternalProject)
  set(bin ${CMAKE_BINARY_DIR}/${F_NAME})
  ExternalProject_Add(${F_NAME}
    SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/${F_DIR}
    BINARY_DIR ${bin}
    CMAKE_ARGS -DCMAKE_CXX_COMPILER=${HOLO_CLANGXX} -DCMAKE_BUILD_TYPE=RelWithDebInfo
    INSTALL_COMMAND "" BUILD_ALWAYS ON)
  _holo_fuzz_add_test(${F_TEST} ${bin}/${F_EXECUTABLE} "${F_SEEDS}" ${bin}/work ${F_MAX_LEN} 20)
endfunction()
