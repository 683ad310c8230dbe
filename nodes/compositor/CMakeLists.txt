holo_add_library(compositor_kernels SOURCES display_kernels.cpp DEPS glm::glm)
add_subdirectory(tests)
