holo_add_library(params SOURCES params.cpp DEPS holo::core yaml-cpp)
