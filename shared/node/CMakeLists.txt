holo_add_library(node SOURCES node.cpp DEPS holo::params holo::msgs holo::log holo::ring holo::shm)
