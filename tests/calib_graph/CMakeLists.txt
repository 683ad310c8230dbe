# Camera calibration in a running graph (holo launch + holo calibrate + hot restarts) and the
# exhibit's `calibration:` key. The stand-in front end is a node so the launch can run it.
holo_add_gtest(calib_exhibit SOURCES exhibit_key_test.cpp DEPS holo::scene LABEL unit TIMEOUT 30)
if(TARGET holo::node AND TARGET holo::launch AND TARGET holo::calib AND TARGET holo_camera_driver
   AND TARGET holo_point_cloud_merger AND TARGET holo::testing)
  holo_add_node(calib_graph_foreground SOURCES foreground_passthrough.cpp DEPS holo::node holo::msgs holo::log)
  holo_add_gtest(calib_graph SOURCES calib_graph_test.cpp
                 DEPS holo::launch holo::ring holo::calib holo::scene holo::testing LABEL integration TIMEOUT 60)
  foreach(dep holo holo-launch holo-node holo-calibrate holo_camera_driver holo_point_cloud_merger
          holo_calib_graph_foreground)
    add_dependencies(test_calib_graph ${dep})
  endforeach()
endif()
