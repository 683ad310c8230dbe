holo_add_node(demo_subscriber SOURCES demo_subscriber.cpp DEPS holo::node)
