holo_add_node(demo_publisher SOURCES demo_publisher.cpp DEPS holo::node)
