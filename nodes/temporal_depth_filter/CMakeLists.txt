holo_add_library(temporal_depth_filter_kernel
  SOURCES pull_push_filter.cpp baselines.cpp depth_filter.cpp
  DEPS holo::core holo_opencv)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tests/CMakeLists.txt)
  add_subdirectory(tests)
endif()
