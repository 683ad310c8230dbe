# shared/image (the Kawase pyramids) is configured here when a build's HOLO_UNITS does not list it.
if(NOT TARGET holo_image)
  add_subdirectory(${CMAKE_SOURCE_DIR}/shared/image ${CMAKE_BINARY_DIR}/shared/image)
endif()
# The expansion reads rho_g with the tracer's Kawase arithmetic (shared/image), so the band it adds
# is exactly the band the tracer blends over.
holo_add_library(merger_kernel SOURCES cloud_merge.cpp DEPS holo::msgs holo::image holo_pcl)
# Capture-set assembly for live cameras (sync: stamp): pure logic, no PCL.
holo_add_library(merger_sync SOURCES stamp_sync.cpp)
if(TARGET holo::node)
  holo_add_node(point_cloud_merger SOURCES main.cpp point_cloud_merger_node.cpp
                DEPS holo::merger_kernel holo::merger_sync holo::node holo::log)
endif()
add_subdirectory(tests)
holo_add_benchmark(merger SOURCES bench_merger.cpp DEPS holo::merger_kernel benchmark::benchmark)
