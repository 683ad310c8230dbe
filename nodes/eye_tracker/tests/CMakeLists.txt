holo_add_gtest(eye_tracker_kernels SOURCES eye_kernels_test.cpp DEPS holo::eye_tracker_kernels LABEL unit
               TIMEOUT 60)
