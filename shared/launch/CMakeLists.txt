holo_add_library(launch SOURCES model.cpp control.cpp supervisor.cpp introspect.cpp DEPS holo::node holo::ring holo::params holo::log holo::process)
holo_add_executable(holo-launch SOURCES ${CMAKE_SOURCE_DIR}/shared/cli/launch/holo_launch.cpp DEPS holo::launch holo::cli)  # the command: shared/cli/launch/
# Benchmarks of the launcher (sources in shared/bench/).
holo_add_benchmark(launch_restart SOURCES ${CMAKE_SOURCE_DIR}/shared/bench/bench_launch_restart.cpp DEPS holo::launch holo::ring holo::msgs holo::process)
# The whole exhibit graph, live, ours then IBL in one run (docs/perf/graph.md). Needs the nodes built.
if(TARGET holo_opencv)
  holo_add_benchmark(graph SOURCES ${CMAKE_SOURCE_DIR}/shared/bench/bench_graph.cpp DEPS holo::launch holo::ring holo::msgs holo::process holo_opencv)
endif()

# Fuzzing the launch-file parser. The seed corpus (fuzz/corpus, plus every file in launch/ and
# tests/launch/data) is replayed, with deterministic mutations, by a plain test on every build;
# the libFuzzer target needs clang and lives in its own small CMake project (fuzz/CMakeLists.txt),
# which -DHOLO_BUILD_FUZZERS=ON builds with clang++ and runs for a bounded time from CTest.
holo_add_gtest(launch_fuzz_corpus SOURCES fuzz/corpus_test.cpp DEPS holo::launch LABEL unit TIMEOUT 60)
holo_add_fuzzer(NAME launch_fuzz DIR fuzz EXECUTABLE fuzz_launch_parser TEST launch.fuzz_parser MAX_LEN 16384
                SEEDS "${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus,${CMAKE_SOURCE_DIR}/launch,${CMAKE_SOURCE_DIR}/tests/launch/data")
