# libFuzzer target for the bag reader: a small project of its own because libFuzzer needs clang
# while the main build uses GCC. Two ways to run it:
#   cmake -G Ninja -S shared/bag/fuzz -B build-bag-fuzz -DCMAKE_CXX_COMPILER=clang++
#   ninja -C build-bag-fuzz && ctest --test-dir build-bag-fuzz --output-on-failure
#   (or by hand: build-bag-fuzz/fuzz_bag_reader NEW_DIR shared/bag/fuzz/corpus)
# or configure the main build with -DHOLO_BUILD_FUZZERS=ON (shared/bag builds this with clang++
# and registers the same CTest test).
cmake_minimum_required(VERSION 3.25)
project(holo_bag_fuzz CXX)
include(${CMAKE_CURRENT_SOURCE_DIR}/../../cmake/holo_fuzz.cmake)
holo_fuzz_project()

find_package(PkgConfig REQUIRED)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(DEFLATE REQUIRED IMPORTED_TARGET libdeflate)
find_package(fmt REQUIRED)

set(B ${HOLO_ROOT}/shared/bag)
holo_fuzz_executable(fuzz_bag_reader SOURCES bag_reader_fuzz.cpp ${B}/mcap.cpp ${B}/compression.cpp ${B}/mcap_reader.cpp
               ${B}/mcap_writer.cpp ${B}/ros2.cpp ${B}/ros_mirror.cpp ${B}/bag.cpp
               ${HOLO_ROOT}/msgs/msgs.cpp)
target_link_libraries(fuzz_bag_reader PRIVATE PkgConfig::LZ4 PkgConfig::ZSTD PkgConfig::DEFLATE fmt::fmt)
holo_fuzz_test(bag.fuzz_reader fuzz_bag_reader SEEDS ${CMAKE_CURRENT_SOURCE_DIR}/corpus MAX_LEN 65536)
