holo_add_library(log SOURCES log.cpp DEPS fmt::fmt)
