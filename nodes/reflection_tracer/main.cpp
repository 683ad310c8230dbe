#include "nodes/reflection_tracer/reflection_tracer_node.hpp"

int main(int argc, char** argv) { return holo::run_node<holo::ReflectionTracerNode>(argc, argv); }
