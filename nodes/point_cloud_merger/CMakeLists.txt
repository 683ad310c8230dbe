# shared/image (the Kawase pyramids) is configured here when a build's HOLO_UNITS does not list it.
if(NOT TARGET holo_image)
  add_subdirectory(${CMAKE_SOURCE_DIR}/shared/image ${CMAKE_BINARY_DIR}/shared/image)
endif()
# The expansion reads rho_g with the tracer's Kawase arithmetic (shared/image), so the band it adds
# is exactly the band the tracer blends over.
holo_add_library(merger_kernel SOURCES cloud_merge.cpp DEPS holo::msgs holo::image holo_pcl)
# holo_pcl carries FLANN's pkg-config link flags, which name -lhdf5 and -lmpi (Debian's flann.pc
# requires hdf5, the OpenMPI flavour). Their directories are not on the default search path.
find_path(HOLO_HDF5_LIBDIR NAMES libhdf5.so
          PATHS /usr/lib/x86_64-linux-gnu/hdf5/openmpi/lib /usr/lib/x86_64-linux-gnu/hdf5/openmpi
                /usr/lib/x86_64-linux-gnu/hdf5/serial/lib /usr/lib/x86_64-linux-gnu/hdf5/serial
          NO_DEFAULT_PATH)
find_path(HOLO_MPI_LIBDIR NAMES libmpi.so PATHS /usr/lib/x86_64-linux-gnu/openmpi/lib NO_DEFAULT_PATH)
foreach(dir ${HOLO_HDF5_LIBDIR} ${HOLO_MPI_LIBDIR})
  if(dir)
    target_link_directories(holo_merger_kernel PUBLIC ${dir})
  endif()
endforeach()
if(TARGET holo::node)
  holo_add_node(point_cloud_merger SOURCES main.cpp point_cloud_merger_node.cpp
                DEPS holo::merger_kernel holo::node holo::log)
endif()
add_subdirectory(tests)
