# Fault tests of the launcher and supervisor (docs/reliability.md): SIGKILLed and SIGSTOPped
# nodes, idle control clients, start-up failures, a stopped launcher. Short versions of the
# scripts/fault_*.sh runs; they run the real binaries, so they depend on them.
holo_add_node(reliability_fail_start SOURCES fail_start_node.cpp DEPS holo::node)
if(NOT TARGET holo::testing)
  message(STATUS "tests/reliability not built: needs the unit shared/testing")
  return()
endif()
holo_add_gtest(reliability_faults SOURCES fault_test.cpp DEPS holo::launch holo::ring holo::node holo::testing
               LABEL integration TIMEOUT 120)
foreach(dep holo holo-launch holo-node holo_demo_publisher holo_demo_relay holo_demo_subscriber
            holo_reliability_fail_start)
  if(TARGET ${dep} AND TARGET test_reliability_faults)
    add_dependencies(test_reliability_faults ${dep})
  endif()
endforeach()
