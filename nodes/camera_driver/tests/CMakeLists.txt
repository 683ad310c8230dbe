holo_add_gtest(camera_driver SOURCES backend_test.cpp DEPS holo::camera_driver_backends LABEL unit TIMEOUT 90)
# The real binary over real rings.
holo_add_gtest(camera_driver_node SOURCES camera_driver_node_test.cpp
               DEPS holo::camera_driver_backends holo::ring LABEL integration TIMEOUT 120)
add_dependencies(test_camera_driver_node holo_camera_driver)
