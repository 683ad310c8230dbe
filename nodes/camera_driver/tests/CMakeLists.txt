holo_add_gtest(camera_driver SOURCES backend_test.cpp DEPS holo::camera_driver_backends LABEL unit TIMEOUT 90)
