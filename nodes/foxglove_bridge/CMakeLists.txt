# The protocol (pure JSON / binary framing), the channel mapping (shared/bag's ROS 2 encoders) and
# the WebSocket server (websocketpp on Boost.Asio), shared by the node and its tests.
holo_add_library(foxglove_bridge_core SOURCES protocol.cpp channels.cpp server.cpp
                 DEPS holo::bag holo::msgs holo::log JsonCpp::JsonCpp websocketpp::websocketpp Boost::system Threads::Threads)
holo_add_node(foxglove_bridge SOURCES foxglove_bridge.cpp DEPS holo::foxglove_bridge_core holo::node holo::ring holo::log)
holo_add_gtest(foxglove_bridge SOURCES tests/protocol_test.cpp DEPS holo::foxglove_bridge_core LABEL unit TIMEOUT 60)
# websocketpp 0.8.2 (Debian 12) names its constructors with template-ids, which C++20 forbids:
# its one includer, server.cpp, is compiled as C++17 (server.hpp keeps websocketpp out of the rest).
set_source_files_properties(server.cpp PROPERTIES COMPILE_OPTIONS "-std=c++17")
holo_add_benchmark(foxglove_encode SOURCES bench_encode.cpp DEPS holo::foxglove_bridge_core)
