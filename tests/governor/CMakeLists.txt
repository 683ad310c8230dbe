# The reflection_tracer's quality governor under a CPU hog, through the real launcher and graph
# (docs/perf/governor.md). Runs real binaries, so it depends on them.
if(NOT TARGET holo::testing OR NOT TARGET holo_rt_governor OR NOT TARGET holo_reflection_tracer)
  message(STATUS "tests/governor not built: needs shared/testing and the reflection_tracer")
  return()
endif()
holo_add_gtest(governor_graph SOURCES governor_test.cpp DEPS holo::launch holo::testing holo::rt_governor
               LABEL integration TIMEOUT 400 SERIAL)
foreach(dep holo-launch holo_camera_driver holo_background_subtractor holo_temporal_depth_filter
            holo_point_cloud_merger holo_reflection_tracer holo_compositor)
  if(TARGET ${dep})
    add_dependencies(test_governor_graph ${dep})
  endif()
endforeach()
