# libFuzzer target for the bag reader: a small project of its own because libFuzzer needs clang
# while the main build uses GCC. Two ways to run it:
#   cmake -G Ninja -S shared/bag/fuzz -B /tmp/bag-fuzz -DCMAKE_CXX_COMPILER=clang++
#   ninja -C /tmp/bag-fuzz && ctest --test-dir /tmp/bag-fuzz --output-on-failure
#   (or by hand: /tmp/bag-fuzz/fuzz_bag_reader NEW_DIR shared/bag/fuzz/corpus)
# or configure the main build with -DHOLO_BUILD_FUZZERS=ON (shared/bag builds this with clang++
# and registers the same CTest test).
cmake_minimum_required(VERSION 3.25)
project(holo_bag_fuzz CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "libFuzzer needs clang: configure with -DCMAKE_CXX_COMPILER=clang++")
endif()
get_filename_component(HOLO_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../../.. ABSOLUTE)

find_package(PkgConfig REQUIRED)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(DEFLATE REQUIRED IMPORTED_TARGET libdeflate)
find_package(fmt REQUIRED)

set(B ${HOLO_ROOT}/shared/bag)
add_executable(fuzz_bag_reader bag_reader_fuzz.cpp ${B}/mcap.cpp ${B}/compression.cpp ${B}/mcap_reader.cpp
               ${B}/mcap_writer.cpp ${B}/ros2.cpp ${B}/ros_mirror.cpp ${B}/bag.cpp
               ${HOLO_ROOT}/msgs/msgs.cpp)
target_include_directories(fuzz_bag_reader PRIVATE ${HOLO_ROOT})
set(SAN -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
target_compile_options(fuzz_bag_reader PRIVATE ${SAN} -g -O1 -fno-omit-frame-pointer)
target_link_options(fuzz_bag_reader PRIVATE ${SAN})
target_link_libraries(fuzz_bag_reader PRIVATE PkgConfig::LZ4 PkgConfig::ZSTD PkgConfig::DEFLATE fmt::fmt)

enable_testing()
set(HOLO_FUZZ_SECONDS 20 CACHE STRING "how long the CTest fuzz run lasts")
add_test(NAME bag.fuzz_reader
         COMMAND ${CMAKE_COMMAND} -DFUZZER=$<TARGET_FILE:fuzz_bag_reader>
                 -DSEEDS=${CMAKE_CURRENT_SOURCE_DIR}/corpus -DWORK=${CMAKE_CURRENT_BINARY_DIR}/work
                 -DSECONDS=${HOLO_FUZZ_SECONDS} -P ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.cmake)
set_tests_properties(bag.fuzz_reader PROPERTIES LABELS unit TIMEOUT 60)
