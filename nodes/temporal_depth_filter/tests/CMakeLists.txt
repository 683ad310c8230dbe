holo_add_gtest(temporal_depth_filter_kernel
  SOURCES pull_push_filter_test.cpp depth_filter_test.cpp
  DEPS holo::temporal_depth_filter_kernel
  LABEL unit TIMEOUT 60)
