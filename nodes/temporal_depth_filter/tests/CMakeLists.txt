holo_add_gtest(temporal_depth_filter_kernel
  SOURCES pull_push_filter_test.cpp depth_filter_test.cpp
  DEPS holo::temporal_depth_filter_kernel
  LABEL unit TIMEOUT 60)
if(TARGET holo::node)
  holo_add_gtest(temporal_depth_filter_config
    SOURCES config_test.cpp ../temporal_depth_filter_node.cpp
    DEPS holo::temporal_depth_filter_kernel holo::node
    LABEL unit TIMEOUT 30)
endif()
