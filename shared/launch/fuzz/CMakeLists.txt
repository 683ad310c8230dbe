# libFuzzer target for the launch-file parser: a small project of its own because libFuzzer needs
# clang while the main build uses GCC (the same arrangement as shared/bag/fuzz). Two ways to run it:
#   cmake -G Ninja -S shared/launch/fuzz -B /tmp/launch-fuzz -DCMAKE_CXX_COMPILER=clang++
#   ninja -C /tmp/launch-fuzz && ctest --test-dir /tmp/launch-fuzz --output-on-failure
#   (or by hand: /tmp/launch-fuzz/fuzz_launch_parser NEW_DIR shared/launch/fuzz/corpus launch tests/launch/data)
# or configure the main build with -DHOLO_BUILD_FUZZERS=ON (shared/launch builds this with
# clang++ and registers the same CTest test). yaml-cpp is the system library (not instrumented):
# the fuzzer steers by coverage of the launcher's own code and params.
cmake_minimum_required(VERSION 3.25)
project(holo_launch_fuzz CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "libFuzzer needs clang: configure with -DCMAKE_CXX_COMPILER=clang++")
endif()
get_filename_component(HOLO_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../../.. ABSOLUTE)

find_package(fmt REQUIRED)
find_package(yaml-cpp REQUIRED)

add_executable(fuzz_launch_parser launch_parser_fuzz.cpp
               ${HOLO_ROOT}/shared/launch/model.cpp ${HOLO_ROOT}/shared/params/params.cpp
               ${HOLO_ROOT}/shared/ring/ring.cpp ${HOLO_ROOT}/shared/ring/reader.cpp
               ${HOLO_ROOT}/shared/ring/segment.cpp ${HOLO_ROOT}/shared/shm/shm.cpp
               ${HOLO_ROOT}/shared/log/log.cpp ${HOLO_ROOT}/msgs/msgs.cpp)
target_include_directories(fuzz_launch_parser PRIVATE ${HOLO_ROOT})
set(SAN -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
target_compile_options(fuzz_launch_parser PRIVATE ${SAN} -g -O1 -fno-omit-frame-pointer)
target_link_options(fuzz_launch_parser PRIVATE ${SAN})
target_link_libraries(fuzz_launch_parser PRIVATE yaml-cpp fmt::fmt)

enable_testing()
set(HOLO_FUZZ_SECONDS 20 CACHE STRING "how long the CTest fuzz run lasts")
add_test(NAME launch.fuzz_parser
         COMMAND ${CMAKE_COMMAND} -DFUZZER=$<TARGET_FILE:fuzz_launch_parser>
                 "-DSEEDS=${CMAKE_CURRENT_SOURCE_DIR}/corpus,${HOLO_ROOT}/launch,${HOLO_ROOT}/tests/launch/data"
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/work -DSECONDS=${HOLO_FUZZ_SECONDS}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.cmake)
set_tests_properties(launch.fuzz_parser PROPERTIES LABELS unit TIMEOUT 60)
