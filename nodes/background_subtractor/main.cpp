#include "nodes/background_subtractor/background_subtractor_node.hpp"

int main(int argc, char** argv) { return holo::run_node<holo::BackgroundSubtractorNode>(argc, argv); }
