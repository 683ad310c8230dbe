# Multi-process ring tests: ring_helper is the process the tests fork/exec and SIGKILL.
holo_add_executable(ring_helper SOURCES ring_helper.cpp DEPS holo::ring)
set_target_properties(ring_helper PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
if(TARGET holo::testing)  # the helpers run as holo::testing::NodeProcess
  holo_add_gtest(ring_mp SOURCES ring_mp_test.cpp DEPS holo::ring holo::testing LABEL integration TIMEOUT 90)
else()
  message(STATUS "tests/ring: ring_mp not built: needs the unit shared/testing")
endif()
if(TARGET holo::testing AND TARGET holo-topic)  # `holo topic` against corrupt rings, through the real binary
  holo_add_gtest(ring_cli SOURCES topic_cli_test.cpp DEPS holo::ring holo::testing LABEL integration TIMEOUT 120)
  add_dependencies(test_ring_cli holo-topic)
endif()
if(TARGET holo::testing AND TARGET holo_demo_publisher)  # header.seq across a SIGKILL and a restart
  holo_add_gtest(ring_respawn_seq SOURCES respawn_seq_test.cpp DEPS holo::ring holo::testing LABEL integration TIMEOUT 60)
  add_dependencies(test_ring_respawn_seq holo_demo_publisher)
endif()
if(TARGET test_ring_mp)
  target_compile_definitions(test_ring_mp PRIVATE RING_HELPER="$<TARGET_FILE:ring_helper>")
  add_dependencies(test_ring_mp ring_helper)
endif()
