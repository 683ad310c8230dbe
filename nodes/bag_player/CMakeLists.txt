holo_add_node(bag_player SOURCES bag_player.cpp DEPS holo::bag holo::node)
