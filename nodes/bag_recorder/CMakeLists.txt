holo_add_node(bag_recorder SOURCES bag_recorder.cpp DEPS holo::bag holo::node)
