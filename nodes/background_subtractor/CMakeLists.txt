holo_add_library(background_subtractor_kernel
  SOURCES mask_kernel.cpp
  DEPS holo::core holo::seq holo_opencv)
if(TARGET holo::node)
  holo_add_node(background_subtractor SOURCES main.cpp background_subtractor_node.cpp
                DEPS holo::background_subtractor_kernel holo::node holo::msgs holo::log holo::synth)
endif()
add_subdirectory(tests)
