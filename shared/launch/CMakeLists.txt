holo_add_library(launch SOURCES model.cpp DEPS holo::node holo::ring holo::params holo::log)
