holo_add_library(compositor_kernels SOURCES display_kernels.cpp DEPS glm::glm)
holo_add_library(compositor_window SOURCES display_window.cpp DEPS holo::core glfw OpenGL::GL)
if(TARGET holo::node AND TARGET holo::synth)
  holo_add_node(compositor SOURCES main.cpp compositor_node.cpp
                DEPS holo::compositor_kernels holo::compositor_window holo::node holo::log holo::synth
                     holo_opencv)
endif()
add_subdirectory(tests)
