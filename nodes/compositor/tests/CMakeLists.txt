holo_add_gtest(compositor_kernels SOURCES display_kernels_test.cpp DEPS holo::compositor_kernels
               LABEL unit TIMEOUT 30)
if(TARGET holo::compositor_health)
  holo_add_gtest(compositor_health SOURCES graph_health_test.cpp DEPS holo::compositor_health LABEL unit TIMEOUT 30)
endif()
if(TARGET holo_compositor)
  holo_add_gtest(compositor_overlay SOURCES compositor_overlay_test.cpp DEPS holo::testing holo::ring holo::msgs
                 LABEL integration TIMEOUT 60)
  add_dependencies(test_compositor_overlay holo_compositor)
endif()
# The node binary between two rings (headless): the published canvas is compose() of each view set.
if(TARGET holo_compositor AND TARGET holo_ring AND TARGET holo_process)
  holo_add_gtest(compositor_node SOURCES compositor_node_test.cpp
                 DEPS holo::compositor_kernels holo::ring holo::msgs holo::process LABEL integration TIMEOUT 60)
  add_dependencies(test_compositor_node holo_compositor)
endif()
