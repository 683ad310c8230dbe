# dds_bridge across processes (loopback only): the independent Python reader, two bridges in
# lockstep, the node's configuration errors; the two-launch split of an exhibit; the benchmark.
if(NOT TARGET holo::testing OR NOT TARGET holo_dds_bridge)
  message(STATUS "tests/dds not built: needs shared/testing and nodes/dds_bridge")
  return()
endif()

# The independent reader runs on the venv's Python (scripts/setup.sh: pip install cyclonedds).
holo_add_python_checked_gtest(dds_processes SOURCES dds_bridge_test.cpp
                              DEPS holo::ring holo::testing holo::msgs
                              NODE holo_dds_bridge PYTHON_DEFINE HOLO_DDS_PYTHON TIMEOUT 180)

holo_add_benchmark(dds SOURCES bench_dds.cpp DEPS holo::dds_bridge_core holo::ring holo::shm holo::msgs)


# The two-launch split against a single-machine run: holo_eval_driver (graph_runner) is defined by
# a deferred call of shared/eval; a deferred call here runs after it.
set_property(GLOBAL PROPERTY HOLO_DDS_TESTS_DIR ${CMAKE_CURRENT_SOURCE_DIR})
function(_holo_dds_split_test)
  get_property(dir GLOBAL PROPERTY HOLO_DDS_TESTS_DIR)
  if(TARGET holo_eval_driver)
    holo_add_gtest(dds_split SOURCES ${dir}/dds_split_test.cpp DEPS holo::eval_driver holo::testing
                   LABEL integration TIMEOUT 600)
    foreach(dep holo-launch holo-scene holo_dds_bridge holo_reflection_tracer holo_point_cloud_merger
                holo_compositor holo_camera_driver holo_background_subtractor holo_temporal_depth_filter)
      if(TARGET ${dep})
        add_dependencies(test_dds_split ${dep})
      endif()
    endforeach()
  endif()
endfunction()
cmake_language(DEFER DIRECTORY ${CMAKE_SOURCE_DIR} CALL _holo_dds_split_test)
