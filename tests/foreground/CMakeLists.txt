# Cross-node tests and tools of the foreground stage (background_subtractor -> temporal_depth_filter).
holo_add_library(foreground_synth SOURCES synthetic_sequence.cpp DEPS holo_opencv)
if(TARGET holo::background_subtractor_kernel AND TARGET holo::temporal_depth_filter_kernel)
  holo_add_benchmark(foreground_eval SOURCES foreground_eval.cpp
    DEPS holo::foreground_synth holo::background_subtractor_kernel holo::temporal_depth_filter_kernel holo::core)
endif()
if(TARGET holo::background_subtractor_kernel AND TARGET holo::temporal_depth_filter_kernel)
  holo_add_benchmark(foreground SOURCES foreground_bench.cpp
    DEPS holo::foreground_synth holo::background_subtractor_kernel holo::temporal_depth_filter_kernel holo::core)
endif()
if(TARGET bench_foreground_eval AND TARGET holo::synth)
  target_link_libraries(bench_foreground_eval PRIVATE holo::synth)
  target_compile_definitions(bench_foreground_eval PRIVATE HOLO_HAVE_SYNTH=1)
endif()
# The cross-node test: the real launcher runs camera_driver -> background_subtractor ->
# temporal_depth_filter on a synthetic exhibit; it needs all of them built.
if(TARGET holo::synth AND TARGET holo::ring AND TARGET holo-launch AND TARGET holo_camera_driver
   AND TARGET holo_background_subtractor AND TARGET holo_temporal_depth_filter)
  holo_add_gtest(foreground_pipeline SOURCES foreground_pipeline_test.cpp
    DEPS holo::ring holo::synth holo::msgs holo::temporal_depth_filter_kernel LABEL integration TIMEOUT 180)
  add_dependencies(test_foreground_pipeline holo-launch holo_camera_driver
                   holo_background_subtractor holo_temporal_depth_filter)
endif()
if(TARGET holo::testing AND TARGET holo_temporal_depth_filter)
  holo_add_gtest(temporal_depth_filter_process SOURCES filter_node_test.cpp
    DEPS holo::testing holo::msgs holo_opencv LABEL integration TIMEOUT 60)
  add_dependencies(test_temporal_depth_filter_process holo_temporal_depth_filter)
elseif(NOT TARGET holo::testing)
  message(STATUS "tests/foreground: the node process tests need the unit shared/testing")
endif()
if(TARGET holo::testing AND TARGET holo_background_subtractor)
  holo_add_gtest(background_subtractor_process SOURCES subtractor_node_test.cpp
    DEPS holo::testing holo::msgs holo_opencv LABEL integration TIMEOUT 60)
  add_dependencies(test_background_subtractor_process holo_background_subtractor)
endif()
