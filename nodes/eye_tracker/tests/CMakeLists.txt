holo_add_gtest(eye_tracker_kernels SOURCES eye_kernels_test.cpp DEPS holo::eye_tracker_kernels LABEL unit
               TIMEOUT 60)
if(TARGET holo::node)
  holo_add_gtest(eye_tracker_config SOURCES config_test.cpp ../eye_tracker_node.cpp
                 DEPS holo::eye_tracker_kernels holo::node LABEL unit TIMEOUT 30)
endif()
