holo_add_gtest(compositor_kernels SOURCES display_kernels_test.cpp DEPS holo::compositor_kernels
               LABEL unit TIMEOUT 30)
