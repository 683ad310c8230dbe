# shared/image (the Kawase pyramids) is configured here when a build's HOLO_UNITS does not list it.
if(NOT TARGET holo_image)
  add_subdirectory(${CMAKE_SOURCE_DIR}/shared/image ${CMAKE_BINARY_DIR}/shared/image)
endif()
# oneTBB (Embree's own task scheduler) runs the kernels' parallel loops when found (parallel.hpp).
find_package(TBB CONFIG QUIET)
set(HOLO_RT_TBB_DEPS)
if(TBB_FOUND)
  set(HOLO_RT_TBB_DEPS TBB::tbb)
endif()
holo_add_library(rt_kernels
  SOURCES ibl.cpp point_grid.cpp tracer.cpp embree_backend.cpp
  DEPS holo::image holo::material holo::core holo::msgs glm::glm embree Threads::Threads ${HOLO_RT_TBB_DEPS})
if(TBB_FOUND)
  target_compile_definitions(holo_rt_kernels PUBLIC HOLO_RT_TBB=1)
endif()
# The quality governor (frame_budget_ms): front file, controller, render-scale resampling.
holo_add_library(rt_governor SOURCES governor.cpp DEPS holo::rt_kernels holo::params fmt::fmt)
if(TARGET holo::node AND TARGET holo::synth)
  holo_add_library(rt_setup SOURCES scene_setup.cpp DEPS holo::rt_kernels holo::scene holo::synth)
  holo_add_node(reflection_tracer SOURCES main.cpp reflection_tracer_node.cpp truth_swap.cpp
                DEPS holo::rt_setup holo::node holo::log holo::pathtracer)
  target_link_libraries(holo_reflection_tracer PRIVATE holo::rt_governor)
endif()
add_subdirectory(tests)
if(TARGET holo_rt_setup)
  holo_add_benchmark(reflection SOURCES bench_reflection.cpp DEPS holo::rt_setup)
  holo_add_benchmark(tracer SOURCES bench_tracer.cpp DEPS holo::rt_setup benchmark::benchmark)
endif()
