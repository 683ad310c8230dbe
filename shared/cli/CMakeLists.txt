holo_add_executable(holo SOURCES holo.cpp)
holo_add_executable(holo-node SOURCES node_cli.cpp DEPS holo::launch)
holo_add_executable(holo-topic SOURCES topic_cli.cpp DEPS holo::launch holo::ring holo::msgs)
