holo_add_library(shm SOURCES shm.cpp DEPS holo::core)
holo_add_gtest(shm SOURCES shm_test.cpp DEPS holo::shm LABEL unit TIMEOUT 60)
