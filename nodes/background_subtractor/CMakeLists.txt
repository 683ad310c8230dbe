holo_add_library(background_subtractor_kernel
  SOURCES mask_kernel.cpp
  DEPS holo::core holo_opencv)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tests/CMakeLists.txt)
  add_subdirectory(tests)
endif()
