# Implementation (node.cpp, on top of shared/ring) in progress: header-only until then.
holo_add_library(node DEPS holo::params holo::msgs holo::log)
