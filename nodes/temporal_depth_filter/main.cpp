#include "nodes/temporal_depth_filter/temporal_depth_filter_node.hpp"

int main(int argc, char** argv) { return holo::run_node<holo::TemporalDepthFilterNode>(argc, argv); }
