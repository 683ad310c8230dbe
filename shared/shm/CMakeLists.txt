holo_add_library(shm DEPS holo::core)
