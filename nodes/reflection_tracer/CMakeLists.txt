holo_add_library(rt_kawase SOURCES kawase.cpp DEPS glm::glm)
holo_add_library(rt_kernels
  SOURCES ibl.cpp point_grid.cpp tracer.cpp embree_backend.cpp
  DEPS holo::rt_kawase holo::material holo::core holo::msgs glm::glm embree Threads::Threads)
add_subdirectory(tests)
