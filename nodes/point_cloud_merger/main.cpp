#include "nodes/point_cloud_merger/point_cloud_merger_node.hpp"

int main(int argc, char** argv) { return holo::run_node<holo::PointCloudMergerNode>(argc, argv); }
