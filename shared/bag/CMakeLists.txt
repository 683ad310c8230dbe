# libdeflate-dev (CRC-32; Debian installs it with libtiff-dev/libgdal-dev, listed for setup.sh).
pkg_check_modules(DEFLATE REQUIRED IMPORTED_TARGET libdeflate)

holo_add_library(bag
  SOURCES mcap.cpp compression.cpp mcap_writer.cpp mcap_reader.cpp recover.cpp ros2.cpp ros_mirror.cpp bag.cpp ros2_bag.cpp
  DEPS holo::core holo::msgs PkgConfig::LZ4 PkgConfig::ZSTD PkgConfig::DEFLATE)

holo_add_gtest(bag
  SOURCES mcap_test.cpp ros2_test.cpp ros2_bag_test.cpp recover_test.cpp
  DEPS holo::bag $<TARGET_NAME_IF_EXISTS:holo::testing> LABEL unit TIMEOUT 60)  # holo::testing: configured later, if at all

# `holo bag` (shared/cli/bag/): record/play exec the bag_recorder/bag_player nodes built beside it.
holo_add_executable(holo-bag SOURCES ${CMAKE_SOURCE_DIR}/shared/cli/bag/holo_bag.cpp DEPS holo::bag holo::cli holo::launch)

# Fuzzing. The seed corpus (fuzz/corpus: bags from bag_sample and from Python's mcap writer) is
# replayed, with deterministic mutations, by a plain test on every build; the libFuzzer target
# needs clang and lives in its own small CMake project (fuzz/CMakeLists.txt), which
# -DHOLO_BUILD_FUZZERS=ON builds with clang++ and runs for a bounded time from CTest.
holo_add_gtest(bag_fuzz_corpus SOURCES fuzz/corpus_test.cpp DEPS holo::bag LABEL unit TIMEOUT 60)
holo_add_fuzzer(NAME bag_fuzz DIR fuzz EXECUTABLE fuzz_bag_reader TEST bag.fuzz_reader MAX_LEN 65536
                SEEDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus)

find_package(ZLIB)  # the benchmark (shared/bench/bench_bag.cpp) compares the CRC with zlib's
if(ZLIB_FOUND)
  holo_add_benchmark(bag SOURCES ${CMAKE_SOURCE_DIR}/shared/bench/bench_bag.cpp DEPS holo::bag benchmark::benchmark ZLIB::ZLIB)
endif()
