# Every dependency the project builds against, found once. A missing one fails at configure time
# with the Debian package that provides it (scripts/setup.sh installs them all).

macro(holo_require pkg debian)
  find_package(${pkg} ${ARGN} QUIET)
  if(NOT ${pkg}_FOUND)
    message(FATAL_ERROR "HoloPyramid needs ${pkg}: apt-get install ${debian} (or run scripts/setup.sh)")
  endif()
endmacro()

find_package(Threads REQUIRED)
holo_require(OpenCV libopencv-dev 4.6 COMPONENTS core imgproc video videoio imgcodecs calib3d
             objdetect tracking aruco)
holo_require(embree libembree-dev 3.13)
holo_require(yaml-cpp libyaml-cpp-dev)
holo_require(fmt libfmt-dev)
holo_require(Eigen3 libeigen3-dev)
holo_require(OpenEXR libopenexr-dev)
# PNG files through libpng, not OpenCV imgcodecs (shared/synth/image_io.cpp says why).
holo_require(PNG libpng-dev)
holo_require(glfw3 libglfw3-dev)
holo_require(glm libglm-dev)
holo_require(GTest libgtest-dev)
holo_require(benchmark libbenchmark-dev)
holo_require(assimp libassimp-dev)
# Only these PCL components: io and visualization pull in VTK, whose Debian config needs MPI.
holo_require(PCL libpcl-dev 1.13 COMPONENTS common filters kdtree search)
holo_require(OpenGL libgl-dev)
# Eclipse Cyclone DDS (C API, target CycloneDDS::ddsc) for nodes/dds_bridge; idlc comes with cyclonedds-tools.
holo_require(CycloneDDS "cyclonedds-dev cyclonedds-tools" 0.10)
# WebSocket server (header-only websocketpp on Boost.Asio) and JSON for nodes/foxglove_bridge.
holo_require(websocketpp libwebsocketpp-dev)
holo_require(Boost libboost-system-dev 1.74 COMPONENTS system)
holo_require(jsoncpp libjsoncpp-dev)
# Argument parsing of the holo verbs (shared/cli/common/args.hpp).
holo_require(CLI11 libcli11-dev 2.1)

find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBUSB REQUIRED IMPORTED_TARGET libusb-1.0)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(FLANN REQUIRED IMPORTED_TARGET flann)

# PCL exports plain variables; wrap them in one interface target so flags stay off the globals.
add_library(holo_pcl INTERFACE)
target_include_directories(holo_pcl SYSTEM INTERFACE ${PCL_INCLUDE_DIRS})
target_link_libraries(holo_pcl INTERFACE ${PCL_LIBRARIES})
target_compile_definitions(holo_pcl INTERFACE ${PCL_DEFINITIONS})
# PCL brings FLANN's pkg-config link flags, which name -lhdf5 and -lmpi (Debian's flann.pc requires
# the OpenMPI flavour of hdf5); their directories are not on the default linker search path.
find_path(HOLO_HDF5_LIBDIR NAMES libhdf5.so
          PATHS /usr/lib/x86_64-linux-gnu/hdf5/openmpi/lib /usr/lib/x86_64-linux-gnu/hdf5/openmpi
                /usr/lib/x86_64-linux-gnu/hdf5/serial/lib /usr/lib/x86_64-linux-gnu/hdf5/serial
          NO_DEFAULT_PATH)
find_path(HOLO_MPI_LIBDIR NAMES libmpi.so PATHS /usr/lib/x86_64-linux-gnu/openmpi/lib NO_DEFAULT_PATH)
foreach(dir ${HOLO_HDF5_LIBDIR} ${HOLO_MPI_LIBDIR})
  if(dir)
    target_link_directories(holo_pcl INTERFACE ${dir})
  endif()
endforeach()

add_library(holo_opencv INTERFACE)
target_include_directories(holo_opencv SYSTEM INTERFACE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(holo_opencv INTERFACE ${OpenCV_LIBS})
