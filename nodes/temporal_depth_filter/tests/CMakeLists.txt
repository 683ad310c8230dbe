holo_add_gtest(temporal_depth_filter_kernel
  SOURCES pull_push_filter_test.cpp depth_filter_test.cpp pull_push_previous.cpp
  DEPS holo::temporal_depth_filter_kernel
  LABEL unit TIMEOUT 60)
if(TARGET holo::node)
  holo_add_gtest(temporal_depth_filter_config
    SOURCES config_test.cpp ../temporal_depth_filter_node.cpp
    DEPS holo::temporal_depth_filter_kernel holo::node holo::synth
    LABEL unit TIMEOUT 30)
endif()
# msgs' too-close depth code from the sensor model through the filter (README R14).
if(TARGET holo::synth)
  holo_add_gtest(temporal_depth_filter_too_close
    SOURCES too_close_test.cpp
    DEPS holo::temporal_depth_filter_kernel holo::synth holo::msgs
    LABEL unit TIMEOUT 60)
endif()
