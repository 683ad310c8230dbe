holo_add_library(pathtracer SOURCES pathtracer.cpp DEPS holo::scene holo_opencv)
