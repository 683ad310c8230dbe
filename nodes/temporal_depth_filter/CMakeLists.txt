holo_add_library(temporal_depth_filter_kernel
  SOURCES pull_push_filter.cpp baselines.cpp depth_filter.cpp
  DEPS holo::core holo::seq holo::msgs holo_opencv)
if(TARGET holo::node)
  holo_add_node(temporal_depth_filter SOURCES main.cpp temporal_depth_filter_node.cpp
                DEPS holo::temporal_depth_filter_kernel holo::node holo::msgs holo::log holo::synth)
endif()
add_subdirectory(tests)
holo_add_benchmark(pull_push SOURCES bench_pull_push.cpp tests/pull_push_previous.cpp DEPS holo::temporal_depth_filter_kernel benchmark::benchmark)
