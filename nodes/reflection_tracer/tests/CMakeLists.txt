holo_add_gtest(reflection_tracer_kernels
  SOURCES ibl_test.cpp tracer_test.cpp
  DEPS holo::rt_kernels LABEL unit TIMEOUT 90)
holo_add_gtest(reflection_tracer_governor
  SOURCES governor_test.cpp
  DEPS holo::rt_governor LABEL unit TIMEOUT 60)
