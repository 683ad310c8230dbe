holo_add_gtest(camera_driver SOURCES backend_test.cpp DEPS holo::camera_driver_backends LABEL unit TIMEOUT 90)
# The real binary over real rings (through the test harness, shared/testing).
if(TARGET holo::testing)
  holo_add_gtest(camera_driver_node SOURCES camera_driver_node_test.cpp
                 DEPS holo::camera_driver_backends holo::ring holo::testing LABEL integration TIMEOUT 120)
  add_dependencies(test_camera_driver_node holo_camera_driver)
endif()
if(TARGET holo_zed2)
  target_compile_definitions(test_camera_driver PRIVATE HOLO_HAVE_ZED2=1)
  if(TARGET test_camera_driver_node)
    target_compile_definitions(test_camera_driver_node PRIVATE HOLO_HAVE_ZED2=1)
  endif()
endif()
