holo_add_library(ring SOURCES segment.cpp ring.cpp reader.cpp DEPS holo::shm holo::msgs holo::core holo::log)
holo_add_gtest(ring SOURCES ring_test.cpp ring_corrupt_test.cpp DEPS holo::ring LABEL unit TIMEOUT 60)
holo_add_benchmark(ring SOURCES ${CMAKE_SOURCE_DIR}/shared/bench/bench_ring.cpp DEPS holo::ring)  # the program: shared/bench/
