holo_add_gtest(background_subtractor_kernel
  SOURCES mask_kernel_test.cpp
  DEPS holo::background_subtractor_kernel
  LABEL unit TIMEOUT 60)
