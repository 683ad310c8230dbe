holo_add_library(msgs SOURCES msgs.cpp)
