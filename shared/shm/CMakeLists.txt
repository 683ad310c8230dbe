holo_add_library(shm SOURCES shm.cpp DEPS holo::core)
