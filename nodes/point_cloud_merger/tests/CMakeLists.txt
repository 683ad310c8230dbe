holo_add_gtest(point_cloud_merger_kernel SOURCES cloud_merge_test.cpp
               DEPS holo::merger_kernel LABEL unit TIMEOUT 60)
holo_add_gtest(point_cloud_merger_sync SOURCES stamp_sync_test.cpp
               DEPS holo::merger_sync LABEL unit TIMEOUT 30)
