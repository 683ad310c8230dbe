holo_add_library(compositor_kernels SOURCES display_kernels.cpp DEPS glm::glm)
# Lets GCC turn tone_channel()'s ternaries into vector selects (with trapping maths it keeps them
# as branches and leaves the row loop scalar). It changes no value, only the assumption that no
# code inspects floating-point exception flags; display_kernels_test checks compose() against
# the scalar reference byte for byte.
set_source_files_properties(display_kernels.cpp PROPERTIES COMPILE_OPTIONS -fno-trapping-math)
holo_add_library(compositor_window SOURCES display_window.cpp DEPS holo::core glfw OpenGL::GL)
if(TARGET holo::node)
  holo_add_library(compositor_health SOURCES graph_health.cpp DEPS holo::node holo::shm fmt::fmt)
endif()
if(TARGET holo::node AND TARGET holo::synth)
  holo_add_node(compositor SOURCES main.cpp compositor_node.cpp
                DEPS holo::compositor_kernels holo::compositor_window holo::compositor_health holo::node holo::log holo::synth
                     holo_opencv)
endif()
add_subdirectory(tests)
# The previous kernel (tests/compose_previous.hpp) is compiled into the benchmark with the same flag
# as display_kernels.cpp, so the baseline's row loop is vectorised as it was in the node.
set_source_files_properties(bench_compositor.cpp PROPERTIES COMPILE_OPTIONS -fno-trapping-math)
holo_add_benchmark(compositor SOURCES bench_compositor.cpp DEPS holo::compositor_kernels benchmark::benchmark)
