# The codec (ring slot <-> ROS 2 CDR, reusing shared/bag's encoders) and the Cyclone layer, shared by
# the node, its tests and the benchmark in tests/dds.
holo_add_library(dds_bridge_core SOURCES dds_cdr.cpp slot_codec.cpp DEPS holo::bag holo::msgs CycloneDDS::ddsc)
holo_add_node(dds_bridge SOURCES dds_bridge.cpp DEPS holo::dds_bridge_core holo::node holo::ring holo::log)
holo_add_gtest(dds_bridge SOURCES tests/slot_codec_test.cpp tests/dds_cdr_test.cpp
               DEPS holo::dds_bridge_core LABEL unit TIMEOUT 60)
