#include "nodes/eye_tracker/eye_tracker_node.hpp"

int main(int argc, char** argv) { return holo::run_node<holo::EyeTrackerNode>(argc, argv); }
