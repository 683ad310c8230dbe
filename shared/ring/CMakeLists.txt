holo_add_library(ring DEPS holo::shm holo::msgs holo::core)
