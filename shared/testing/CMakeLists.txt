# Test harness for tests that run node binaries against rings the test creates: child processes
# (spawn, wait, stop, reap), a unique shm prefix that removes every segment under it, status
# segments as a launcher makes them, ring waits, temp dirs and frames with known contents. Linked
# by tests only.
if(TARGET holo::ring AND TARGET holo::node)
  holo_add_library(testing SOURCES node_process.cpp shm_prefix.cpp ring_wait.cpp temp_dir.cpp node_docs.cpp
    test_frames.cpp DEPS holo::core holo::process holo::shm holo::ring holo::node holo::msgs)
  # For a test in a unit configured before this one (shared/bag), which links holo::testing
  # through $<TARGET_NAME_IF_EXISTS:holo::testing> and skips the cases that need it without.
  target_compile_definitions(holo_testing INTERFACE HOLO_HAVE_TESTING=1)
  holo_add_gtest(testing SOURCES testing_test.cpp DEPS holo::testing LABEL unit TIMEOUT 60)
else()
  message(STATUS "holo::testing not built: needs the units shared/ring and shared/node")
endif()
