holo_add_library(eye_tracker_kernels SOURCES head_tracker.cpp eye_estimator.cpp
                 DEPS holo::core holo::msgs holo_opencv)
if(TARGET holo::node)
  holo_add_node(eye_tracker SOURCES main.cpp eye_tracker_node.cpp
                DEPS holo::eye_tracker_kernels holo::node holo::log)
endif()
holo_add_benchmark(eye_tracker SOURCES bench_eye_tracker.cpp DEPS holo::eye_tracker_kernels)
add_subdirectory(tests)
