#include "nodes/compositor/compositor_node.hpp"

int main(int argc, char** argv) { return holo::run_node<holo::CompositorNode>(argc, argv); }
