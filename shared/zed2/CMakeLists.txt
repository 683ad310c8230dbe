find_package(PkgConfig REQUIRED)
holo_add_library(zed2
  SOURCES calibration.cpp discovery.cpp v4l2_source.cpp fake_source.cpp stereo.cpp stereo_eval.cpp zed2_backend.cpp
  DEPS holo::core holo::msgs holo_opencv PkgConfig::LIBUSB)
holo_add_benchmark(zed2_stereo SOURCES ${CMAKE_SOURCE_DIR}/shared/bench/bench_zed2_stereo.cpp DEPS holo::zed2)  # the program: shared/bench/
holo_add_executable(holo-zed2 SOURCES ${CMAKE_SOURCE_DIR}/shared/cli/zed2/holo_zed2.cpp DEPS holo::zed2 holo::cli)  # the command: shared/cli/zed2/
