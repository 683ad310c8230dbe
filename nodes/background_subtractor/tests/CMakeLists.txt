holo_add_gtest(background_subtractor_kernel
  SOURCES mask_kernel_test.cpp
  DEPS holo::background_subtractor_kernel
  LABEL unit TIMEOUT 60)
if(TARGET holo::node)
  holo_add_gtest(background_subtractor_config
    SOURCES config_test.cpp ../background_subtractor_node.cpp
    DEPS holo::background_subtractor_kernel holo::node holo::synth
    LABEL unit TIMEOUT 30)
endif()
