holo_add_gtest(point_cloud_merger_kernel SOURCES cloud_merge_test.cpp
               DEPS holo::merger_kernel LABEL unit TIMEOUT 60)
