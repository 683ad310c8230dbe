# libFuzzer target for the launch-file parser: a small project of its own because libFuzzer needs
# clang while the main build uses GCC (the same arrangement as shared/bag/fuzz). Two ways to run it:
#   cmake -G Ninja -S shared/launch/fuzz -B build-launch-fuzz -DCMAKE_CXX_COMPILER=clang++
#   ninja -C build-launch-fuzz && ctest --test-dir build-launch-fuzz --output-on-failure
#   (or by hand: build-launch-fuzz/fuzz_launch_parser NEW_DIR shared/launch/fuzz/corpus launch tests/launch/data)
# or configure the main build with -DHOLO_BUILD_FUZZERS=ON (shared/launch builds this with
# clang++ and registers the same CTest test). yaml-cpp is the system library (not instrumented):
# the fuzzer steers by coverage of the launcher's own code and params.
cmake_minimum_required(VERSION 3.25)
project(holo_launch_fuzz CXX)
include(${CMAKE_CURRENT_SOURCE_DIR}/../../cmake/holo_fuzz.cmake)
holo_fuzz_project()

find_package(fmt REQUIRED)
find_package(yaml-cpp REQUIRED)

holo_fuzz_executable(fuzz_launch_parser SOURCES launch_parser_fuzz.cpp
                     ${HOLO_ROOT}/shared/launch/model.cpp ${HOLO_ROOT}/shared/params/params.cpp
                     ${HOLO_ROOT}/shared/ring/ring.cpp ${HOLO_ROOT}/shared/ring/reader.cpp
                     ${HOLO_ROOT}/shared/ring/segment.cpp ${HOLO_ROOT}/shared/shm/shm.cpp
                     ${HOLO_ROOT}/shared/log/log.cpp ${HOLO_ROOT}/msgs/msgs.cpp)
target_link_libraries(fuzz_launch_parser PRIVATE yaml-cpp fmt::fmt)
holo_fuzz_test(launch.fuzz_parser fuzz_launch_parser MAX_LEN 16384
               SEEDS "${CMAKE_CURRENT_SOURCE_DIR}/corpus,${HOLO_ROOT}/launch,${HOLO_ROOT}/tests/launch/data")
