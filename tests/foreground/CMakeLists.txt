# Cross-node tests and tools of the foreground stage (background_subtractor -> temporal_depth_filter).
holo_add_library(foreground_synth SOURCES synthetic_sequence.cpp DEPS holo_opencv)
if(TARGET holo::background_subtractor_kernel AND TARGET holo::temporal_depth_filter_kernel)
  holo_add_benchmark(foreground_eval SOURCES foreground_eval.cpp
    DEPS holo::foreground_synth holo::background_subtractor_kernel holo::temporal_depth_filter_kernel)
endif()
if(TARGET holo::background_subtractor_kernel AND TARGET holo::temporal_depth_filter_kernel)
  holo_add_benchmark(foreground SOURCES foreground_bench.cpp
    DEPS holo::foreground_synth holo::background_subtractor_kernel holo::temporal_depth_filter_kernel)
endif()
