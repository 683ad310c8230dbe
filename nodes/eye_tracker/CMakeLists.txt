holo_add_library(eye_tracker_kernels SOURCES head_tracker.cpp eye_estimator.cpp
                 DEPS holo::core holo::msgs holo_opencv)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/eye_tracker_node.cpp AND TARGET holo_node)
  holo_add_node(eye_tracker SOURCES eye_tracker_node.cpp main.cpp
                DEPS holo::eye_tracker_kernels holo::node holo::log)
endif()
add_subdirectory(tests)
