holo_add_node(demo_relay SOURCES demo_relay.cpp DEPS holo::node)
